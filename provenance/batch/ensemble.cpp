#include "provenance/batch/ensemble.hpp"

#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <unordered_map>

#include "provenance/manifest/keys.hpp"
#include "provenance/run/run_bursts.hpp"
#include "storage/checkpoint.hpp"
#include "storage/flow_start.hpp"
#include "storage/profiles_h5.hpp"

namespace chute::provenance {

namespace {

double first_burst_after(const storage::RunStore& store, const std::string& id, double t) {
  const auto c = run_burst_catalogue(store, id, catalogue_options(store, id));
  for (const auto& b : c.bursts)
    if (b.burst.start_time >= t) return b.burst.start_time;
  return std::numeric_limits<double>::quiet_NaN();
}

// RMS over the mobile particles of their displacement between two states of one pile
// (matched by id), minimum image in x and y.
double rms_displacement(const core::State& a, const core::State& b) {
  std::unordered_map<std::uint64_t, std::size_t> index;
  for (std::size_t k = 0; k < b.particles.size(); ++k) index.emplace(b.particles.id[k], k);
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t k = 0; k < a.particles.size(); ++k) {
    if (a.particles.frozen[k]) continue;
    const auto it = index.find(a.particles.id[k]);
    if (it == index.end()) continue;
    core::Vec3 d = a.particles.position[k] - b.particles.position[it->second];
    d.x() -= a.box.lx * std::round(d.x() / a.box.lx);
    d.y() -= a.box.ly * std::round(d.y() / a.box.ly);
    sum += d.squaredNorm();
    ++n;
  }
  return n > 0 ? std::sqrt(sum / static_cast<double>(n)) : std::numeric_limits<double>::quiet_NaN();
}

// The kinetic energy series as time -> total.
std::map<double, double> energy_of(const storage::RunStore& store, const std::string& id) {
  storage::ReadOptions o;
  o.profiles_from_step = std::numeric_limits<std::uint64_t>::max();
  std::map<double, double> out;
  for (const auto& e : storage::read_profiles(store.profiles_path(id), o).kinetic_energy)
    out.emplace(e.time, e.total());
  return out;
}

}  // namespace

std::vector<ForkRequest> ensemble_requests(const EnsembleRequest& r) {
  if (r.members < 2) throw std::invalid_argument("--members: expected 2 or more");
  std::vector<ForkRequest> out;
  for (std::size_t k = 0; k < r.members; ++k) {
    ForkRequest f;
    f.parent_run = r.parent_run;
    f.parent_step = r.parent_step;
    if (r.until) f.assignments.push_back("run.duration=" + format_float(*r.until));
    if (r.checkpoint_every)
      f.assignments.push_back("run.checkpoint_every=" + format_float(*r.checkpoint_every));
    f.note = "ensemble member " + std::to_string(k) + " of " + std::to_string(r.members) +
             (k == 0 ? " (unperturbed)" : ", velocities x (1 + " + format_float(r.eps) + " xi)");
    if (k > 0) f.perturbation = ForkOrigin::Perturbation{r.eps, k};
    out.push_back(f);
  }
  return out;
}

EnsembleReport analyse_ensemble(const storage::RunStore& store, const EnsembleRequest& r,
                                const std::vector<std::string>& ids) {
  EnsembleReport rep;
  const storage::RunStatus parent = store.status(r.parent_run);
  const auto flow_start = storage::recorded_flow_start(store, parent);
  const double dt = recorded_manifest(parent).run.dt;
  rep.fork_time = flow_start ? static_cast<double>(r.parent_step - *flow_start) * dt : 0.0;
  rep.parent_next_burst_start = first_burst_after(store, r.parent_run, rep.fork_time);

  std::map<std::uint64_t, std::string> parent_digests;
  for (const auto& d : parent.digests) parent_digests.emplace(d.step, d.digest);
  const storage::RunStatus zero = store.status(ids.front());
  for (const auto& d : zero.digests)
    if (const auto it = parent_digests.find(d.step); it != parent_digests.end()) {
      ++rep.member0_common_steps;
      rep.member0_mismatches += it->second != d.digest;
    }

  std::map<std::uint64_t, storage::CheckpointRef> zero_checkpoints;
  for (const auto& c : zero.checkpoints)
    if (c.step > r.parent_step) zero_checkpoints.emplace(c.step, c);
  const auto zero_energy = energy_of(store, ids.front());
  for (std::size_t k = 0; k < ids.size(); ++k) {
    MemberReport m;
    m.member = k;
    m.run_id = ids[k];
    const storage::RunStatus s = store.status(ids[k]);
    m.finished = s.finished;
    m.next_burst_start = first_burst_after(store, ids[k], rep.fork_time);
    const auto energy = k == 0 ? zero_energy : energy_of(store, ids[k]);
    // The kinetic energy at every sample both have after the fork (the same nominal times).
    for (const auto& [t, ek] : energy) {
      const auto z = zero_energy.find(t);
      if (t <= rep.fork_time || z == zero_energy.end()) continue;
      m.energy_time.push_back(t);
      m.energy_difference.push_back(std::abs(ek - z->second) / z->second);
    }
    for (const auto& c : s.checkpoints) {
      const auto z = zero_checkpoints.find(c.step);
      if (c.step <= r.parent_step || z == zero_checkpoints.end()) continue;
      const core::State a =
          storage::read_verified_checkpoint(store.objects(), c.address, c.digest).state;
      const core::State b = storage::read_verified_checkpoint(store.objects(), z->second.address,
                                                              z->second.digest)
                                .state;
      const double t = rep.fork_time + static_cast<double>(c.step - r.parent_step) * dt;
      m.time.push_back(t);
      m.rms_displacement.push_back(rms_displacement(a, b));
    }
    rep.members.push_back(std::move(m));
  }
  return rep;
}

}  // namespace chute::provenance
