#include "provenance/manifest/size_limits.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "experiments/chute_pile.hpp"
#include "provenance/manifest/keys.hpp"
#include "provenance/manifest/manifest_adapters.hpp"

namespace chute::provenance {
namespace {

// Resident bytes per particle: the engine's state and its canonical copy, neighbour list
// entries, contact history and the checkpoint's encoding buffers (measured ~1.2 KB on the
// demo pile; rounded up).
constexpr double kBytesPerParticle = 2048.0;
// Arrays per profile sample on the fine grid (phi, phi_fine, phi_coarse, phi_c, vx, vy,
// vz, shear_rate), 8 bytes each.
constexpr double kBytesPerBinSample = 8.0 * 8.0;
// Written per particle: a compressed checkpoint (measured 170-190 B on the 10-22k-particle
// decisive piles, contact springs included; rounded up) and a snapshot row (text).
constexpr double kCheckpointBytesPerParticle = 256.0;
constexpr double kSnapshotBytesPerParticle = 128.0;
// Columns of the profile file per bin and sample (profiles, variances, weights), 8 bytes
// each, before compression.
constexpr double kFileBytesPerBinSample = 24.0 * 8.0;

// How many samples a series writes: one per interval over the run, and at least one per
// step (a shorter interval samples every step, run_schedule.hpp).
double samples_of(double every, const Manifest& m) {
  if (!(every > 0.0)) return 0.0;
  return m.run.duration / std::max(every, m.run.dt) + 2.0;
}

std::string g3(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

}  // namespace

SizeEstimate estimate_size(const Manifest& m) {
  SizeEstimate e;
  const double area = m.geometry.length * m.geometry.width;
  // A hexagonal monolayer of base spheres (diameter D) under the pile, and the blocks at packing 0.6:
  // volume / fine volume, fines at (1 - f_c) of it, coarse at f_c / alpha^3.
  const double D = m.geometry.base_diameter;
  const double base = area / (D * D * std::sqrt(3.0) / 2.0);
  const double fine_volumes = 0.6 * area * m.geometry.resting_height / (std::numbers::pi / 6.0);
  const double a3 = m.particles.alpha * m.particles.alpha * m.particles.alpha;
  const double fc = m.particles.coarse_mass_fraction;
  e.particles = base + fine_volumes * ((1.0 - fc) + fc / a3);
  e.steps = (m.run.settle_max_time + m.run.duration) / m.run.dt;
  const auto grid = profile_grid(m);
  e.profile_bins = (grid.z_max - grid.z_min) / grid.bin_width;
  // The summary reads the averaging window's profiles back at once; a checkpoint interval's
  // samples are held before they are published.
  double held = 2.0;
  if (m.output.profile_every > 0.0) {
    held += m.output.average_window / m.output.profile_every;
    const double interval = m.run.checkpoint_every > 0.0 ? m.run.checkpoint_every : m.run.duration;
    held += interval / m.output.profile_every;
  }
  e.memory_bytes = e.particles * kBytesPerParticle + e.profile_bins * kBytesPerBinSample * held;
  e.disk_bytes = samples_of(m.run.checkpoint_every, m) * e.particles * kCheckpointBytesPerParticle +
                 samples_of(m.output.snapshot_every, m) * e.particles * kSnapshotBytesPerParticle +
                 samples_of(m.output.profile_every, m) * e.profile_bins * kFileBytesPerBinSample;
  return e;
}

void check_size_limits(const Manifest& m, const std::string& source_name) {
  if (!m.initial.lammps_data.empty()) return;  // the file's own size bounds a data-file start
  const SizeEstimate e = estimate_size(m);
  const LimitsSection& l = m.limits;
  auto refuse = [&](const std::string& what, const std::string& keys, const std::string& limit_key,
                    double limit) {
    throw ManifestError(source_name + ": " + what + " (from " + keys + "), over the limit " +
                        g3(limit) + "; reduce them, or set [limits] " + limit_key +
                        " if you mean it");
  };
  if (!(e.particles <= static_cast<double>(l.max_particles)))
    refuse("the pile would hold about " + g3(e.particles) + " particles",
           "geometry.length, geometry.width, geometry.resting_height", "max_particles",
           static_cast<double>(l.max_particles));
  if (!(e.steps <= static_cast<double>(l.max_steps)))
    refuse("the run would take about " + g3(e.steps) + " steps",
           "(run.settle_max_time + run.duration) / run.dt", "max_steps",
           static_cast<double>(l.max_steps));
  if (!(e.memory_bytes <= l.max_memory_gib * 1073741824.0))
    refuse("the run would need about " + g3(e.memory_bytes / 1073741824.0) + " GiB",
           "the particle count and output.bin_width, output.average_window, output.profile_every",
           "max_memory_gib", l.max_memory_gib);
  if (!(e.disk_bytes <= l.max_disk_gib * 1073741824.0))
    refuse("the run would write about " + g3(e.disk_bytes / 1073741824.0) + " GiB",
           "the particle count and run.checkpoint_every, output.snapshot_every, "
           "output.profile_every, output.bin_width", "max_disk_gib", l.max_disk_gib);
  // A pile with no mobile particle has nothing to flow and no f_c (issue 28: a resting
  // height of 1e-300 built 0 fine and 0 coarse spheres and printed f_c = -nan). Counted
  // only once the estimate says the pile is of a size that can be counted.
  const auto blocks = experiments::block_counts(pile_spec(m));
  if (blocks.fine + blocks.coarse == 0)
    throw ManifestError(source_name + ": geometry.resting_height = " +
                        format_float(m.geometry.resting_height) +
                        " builds a pile of no mobile particles on this base (expected a "
                        "height that holds at least one sphere)");
}

}  // namespace chute::provenance
