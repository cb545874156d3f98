// The engine's parameters, its start from a State, and the velocity-Verlet step.
#include "core/simulation_impl.hpp"

#include <algorithm>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "core/test_fault.hpp"

namespace chute::core {

void check_params(const SimulationParams& sp) {
  if (auto err = sp.contact.validate(); !err.empty()) throw std::invalid_argument(err);
  if (!(sp.dt > 0.0)) throw std::invalid_argument("dt must be > 0");
  if (!(sp.skin > 0.0)) throw std::invalid_argument("neighbor skin must be > 0");
}

void Simulation::Impl::set_params(const SimulationParams& sp) {
  check_params(sp);
  const bool eta_changes = !lists.valid() || sp.contact.k_n != params.contact.k_n ||
                           sp.contact.restitution != params.contact.restitution;
  params = sp;
  coef = {sp.contact.k_n,
          sp.contact.k_t(),
          sp.contact.friction,
          sp.contact.damping_factor(),
          sp.contact.tangential_damping,
          sp.dt};
  integrator.set_constants(p, params.dt);
  if (eta_changes && lists.valid()) rebuild();
}

void Simulation::Impl::step_once() {
  test_fault(comm->rank(), step, 1, FaultPoint::step);  // tests only (core/test_fault.hpp)
  PhaseClock clock(time_phases ? &stats.phase_seconds : nullptr);
  const bool moved = integrator.kick_drift_wrap(
      p, box, params.dt, lists.built_at(), lists.inner_skin());
  clock.lap(&SimulationStats::PhaseSeconds::integrate);
  compute_forces(/*setup=*/false, moved, clock);
  integrator.defer_closing_kick();
  ++step;
}

namespace {

// CHUTE_HALO_OVERLAP: unset, "" or "1" overlap, "0" does not; anything else is refused.
bool halo_overlap_from_environment() {
  const char* asked = std::getenv("CHUTE_HALO_OVERLAP");
  if (asked == nullptr || *asked == '\0' || std::string(asked) == "1") return true;
  if (std::string(asked) == "0") return false;
  throw std::invalid_argument(std::string("environment variable CHUTE_HALO_OVERLAP is '") +
                              asked + "': expected 0 or 1");
}

}  // namespace

void Simulation::Impl::init(const State& initial, const SimulationParams& sp) {
  halo_overlap = halo_overlap_from_environment();
  step = initial.step;
  box = initial.box;
  total_particles = initial.particles.size();
  if (!(box.lx > 0.0 && box.ly > 0.0)) throw std::invalid_argument("box must be positive");
  check_params(sp);
  pending_pairs = initial.pair_history;
  pending_wall = initial.wall_history;
  // of the whole pile: over ranks the ghost width is 2 of it + skin; alone it caps the
  // adaptive skin (next_outer_skin)
  largest_radius = 0.0;
  for (double r : initial.particles.radius) largest_radius = std::max(largest_radius, r);
  if (role == Role::alone) {
    p = initial.particles;
  } else {
    rank.emplace(comm, box, largest_radius, sp.skin);
    std::vector<std::size_t> mine;
    for (std::size_t k = 0; k < initial.particles.size(); ++k)
      if (rank->owner(initial.particles.position[k]) == comm->rank()) mine.push_back(k);
    p = initial.particles;
    p.permute(mine);
    std::vector<std::uint64_t> ids(p.id.begin(), p.id.end());
    std::sort(ids.begin(), ids.end());
    auto owned = [&](std::uint64_t id) { return std::binary_search(ids.begin(), ids.end(), id); };
    std::erase_if(pending_pairs, [&](const PairHistory& h) { return !owned(h.id_a); });
    std::erase_if(pending_wall, [&](const WallHistory& h) { return !owned(h.id); });
  }
  std::sort(pending_pairs.begin(), pending_pairs.end(), id_pair_less);
  std::sort(pending_wall.begin(), pending_wall.end(),
            [](const auto& a, const auto& b) { return a.id < b.id; });
  n_own = p.size();
  wall_history.assign(p.size(), Vec3::Zero());
  wall_touching.assign(p.size(), 0);
  index_ids();
  set_params(sp);
}

}  // namespace chute::core
