// The engine's parameters, its start from a State, and the velocity-Verlet step.
#include "core/simulation_impl.hpp"

#include <algorithm>
#include <stdexcept>

#include "core/test_fault.hpp"

namespace chute::core {

void check_params(const SimulationParams& sp) {
  if (auto err = sp.contact.validate(); !err.empty()) throw std::invalid_argument(err);
  if (!(sp.dt > 0.0)) throw std::invalid_argument("dt must be > 0");
  if (!(sp.skin > 0.0)) throw std::invalid_argument("neighbor skin must be > 0");
}

void Simulation::Impl::set_params(const SimulationParams& sp) {
  check_params(sp);
  const bool eta_changes = !list_valid || sp.contact.k_n != params.contact.k_n ||
                           sp.contact.restitution != params.contact.restitution;
  params = sp;
  coef = {sp.contact.k_n,
          sp.contact.k_t(),
          sp.contact.friction,
          sp.contact.damping_factor(),
          sp.contact.tangential_damping,
          sp.dt};
  integration_constants();
  if (eta_changes && list_valid) rebuild();
}

void Simulation::Impl::integration_constants() {
  const double dtf = 0.5 * params.dt;
  const double dtfrotate = dtf / 0.4;  // I = 0.4 m r^2
  dtf_over_m.resize(p.size());
  dtf_rot_over_i.resize(p.size());
  for (std::size_t k = 0; k < p.size(); ++k) {
    dtf_over_m[k] = dtf / p.mass[k];
    dtf_rot_over_i[k] = dtfrotate / (p.radius[k] * p.radius[k] * p.mass[k]);
  }
}

void Simulation::Impl::half_kick() {
  for_each_item(kick_split, [&](std::size_t k) {
    if (p.frozen[k]) return;
    kick_velocity(k);
    kick_spin(k);
  });
}

void Simulation::Impl::kick_drift_wrap() {
  const double dt = params.dt;
  const double lx = box.lx, ly = box.ly;
  for_each_item(kick_split, [&](std::size_t k) {
    if (p.frozen[k]) return;
    kick_velocity(k);
    const Vec3& v = p.velocity[k];
    Vec3& x = p.position[k];
    double px = x.x() + dt * v.x(), py = x.y() + dt * v.y();
    const double pz = x.z() + dt * v.z();
    wrap_once(px, lx, p.image_x[k]);
    wrap_once(py, ly, p.image_y[k]);
    x = Vec3(px, py, pz);
    kick_spin(k);
  });
}

void Simulation::Impl::step_once() {
  test_fault(comm->rank(), step, 1, FaultPoint::step);  // tests only (core/test_fault.hpp)
  PhaseClock clock(time_phases ? &stats.phase_seconds : nullptr);
  kick_drift_wrap();
  clock.lap(&SimulationStats::PhaseSeconds::integrate);
  compute_forces(/*setup=*/false, clock);
  half_kick();
  clock.lap(&SimulationStats::PhaseSeconds::integrate);
  ++step;
}

void Simulation::Impl::init(const State& initial, const SimulationParams& sp) {
  step = initial.step;
  box = initial.box;
  if (!(box.lx > 0.0 && box.ly > 0.0)) throw std::invalid_argument("box must be positive");
  check_params(sp);
  pending_pairs = initial.pair_history;
  pending_wall = initial.wall_history;
  if (role == Role::alone) {
    p = initial.particles;
  } else {
    for (double r : initial.particles.radius) largest_radius = std::max(largest_radius, r);
    domain.emplace(box, comm->size(), 2.0 * largest_radius + sp.skin);
    std::vector<std::size_t> mine;
    for (std::size_t k = 0; k < initial.particles.size(); ++k)
      if (domain->owner(initial.particles.position[k]) == comm->rank()) mine.push_back(k);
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
