// Whole-manifest checks: the rules that involve more than one key.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "core/periodic_box.hpp"
#include "experiments/chute_setup.hpp"
#include "provenance/manifest/keys.hpp"
#include "provenance/manifest/manifest.hpp"
#include "storage/lammps_data.hpp"

namespace chute::provenance {
namespace {

// Limits in messages: three significant digits, exponent form ("6.14e-05").
std::string sci(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2e", v);
  return buf;
}

// The [initial] type map: every type is fine or coarse, never both; frozen ones are one of
// the two (a frozen type with no species would leave its particles undefined).
void validate_type_map(const Manifest& m, const std::string& source_name) {
  // The lists passed their keys' syntax check, the same parser's (keys.cpp).
  const auto fine = storage::parse_type_list(m.initial.fine_types);
  const auto coarse = storage::parse_type_list(m.initial.coarse_types);
  auto has = [](const std::vector<int>& v, int t) {
    return std::find(v.begin(), v.end(), t) != v.end();
  };
  for (int t : fine)
    if (has(coarse, t))
      throw ManifestError(source_name +
                          ": initial.fine_types and initial.coarse_types both list type " +
                          std::to_string(t));
  for (int t : storage::parse_type_list(m.initial.frozen_types))
    if (!has(fine, t) && !has(coarse, t))
      throw ManifestError(source_name + ": initial.frozen_types lists type " + std::to_string(t) +
                          ", which is in neither initial.fine_types nor initial.coarse_types");
}

}  // namespace

StabilityLimit stability_limit(const core::ContactParams& c, double m_eff) {
  const double t_c = core::collision_time(c, m_eff);
  double limit = t_c;
  std::string by = "normal collision";
  auto tighter = [&](double t, const char* what) {
    if (!(t >= limit)) {  // NaN counts as tighter: it must refuse, not pass
      limit = t;
      by = what;
    }
  };
  // The tangential spring's half period pi / sqrt(k_t / m_eff), by the same rule as the
  // normal one (k_t = 2/7 k_n, the default, is never the tighter).
  if (c.k_t() > 0.0) tighter(std::numbers::pi / std::sqrt(c.k_t() / m_eff), "tangential spring");
  // Dashpots: an explicit step is stable below 2 m / eta; it is held to the same margin.
  const double eta_n = c.damping_factor() * std::sqrt(c.k_n * m_eff);
  if (eta_n > 0.0) tighter(2.0 * m_eff / eta_n, "normal dashpot");
  const double eta_t = c.tangential_damping * eta_n;
  if (eta_t > 0.0) tighter(2.0 * m_eff / eta_t, "tangential dashpot");
  return {t_c, limit / 50.0, limit, by};
}

StabilityLimit stability_limit(const Manifest& m) {
  const double r_min = 0.5 * (1.0 - m.particles.size_spread);
  const double mass = 4.0 / 3.0 * std::numbers::pi * r_min * r_min * r_min;
  // Two equal smallest fines: reduced mass m/2, the shortest collision in the system.
  return stability_limit(m.contact, 0.5 * mass);
}

double minimum_box_side(const Manifest& m) {
  return core::minimum_periodic_side(m.particles.alpha * (1.0 + m.particles.size_spread) / 2.0);
}

void validate_manifest(const Manifest& m, const std::string& source_name) {
  // Every key's own range first, so a Manifest built in code gets the same guarantees as
  // one read from a file. The key table holds the contact law's ranges too, so
  // ContactParams::validate (the engine's own guard) has nothing left to find here.
  for (const auto& k : manifest_keys()) {
    Manifest scratch = m;
    std::string problem = set_value(scratch, k.key, get_value(m, k.key));
    if (!problem.empty())
      throw ManifestError(source_name + ": " + std::string(k.key) + ": " + problem);
  }
  validate_type_map(m, source_name);

  const double side = minimum_box_side(m);
  for (auto [key, value] : {std::pair{"geometry.length", m.geometry.length},
                            std::pair{"geometry.width", m.geometry.width}}) {
    if (value < side)
      throw ManifestError(source_name + ": " + key + " = " + format_float(value) +
                          " is smaller than twice the largest interaction range, " +
                          format_float(side) + " = " + core::kMinimumPeriodicSideRule +
                          " for particles.alpha " + format_float(m.particles.alpha) +
                          " and particles.size_spread " + format_float(m.particles.size_spread));
  }

  const StabilityLimit limit = stability_limit(m);
  if (!(m.run.dt <= limit.dt_max) && limit.shortest_by == "normal collision")
    throw ManifestError(source_name + ": run.dt = " + format_float(m.run.dt) +
                        " exceeds the stability limit t_c/50 = " + sci(limit.dt_max) +
                        " (t_c = " + sci(limit.collision_time) + ", smallest fine-fine collision)");
  if (!(m.run.dt <= limit.dt_max))
    throw ManifestError(source_name + ": run.dt = " + format_float(m.run.dt) +
                        " exceeds the stability limit t/50 = " + sci(limit.dt_max) +
                        " (t = " + sci(limit.shortest_time) + ", the " + limit.shortest_by +
                        " time of the smallest fine-fine pair, from contact.k_n, " +
                        "contact.k_t_ratio, contact.restitution and contact.tangential_damping;" +
                        " collision time t_c = " + sci(limit.collision_time) + ")");

  // Step counts are unsigned 64-bit and times step * dt: keep both exact and finite.
  const double steps = (m.run.settle_max_time + m.run.duration) / m.run.dt;
  if (!(steps <= 9.0e15))
    throw ManifestError(source_name + ": (run.settle_max_time + run.duration) / run.dt = " +
                        sci(steps) + " steps, more than a run can count (9e15)");
  for (auto [key, value] : {std::pair{"run.checkpoint_every", m.run.checkpoint_every},
                            std::pair{"output.profile_every", m.output.profile_every},
                            std::pair{"output.kinetic_energy_every", m.output.kinetic_energy_every},
                            std::pair{"output.snapshot_every", m.output.snapshot_every},
                            std::pair{"output.average_window", m.output.average_window}})
    if (!(value / m.run.dt <= 9.0e15))
      throw ManifestError(source_name + ": " + key + " = " + format_float(value) +
                          " is more than 9e15 steps of run.dt");

  // The profile grid spans z_min..z_max (experiments::profile_grid); a bin wider than that
  // leaves no bin, one far narrower leaves more bins than memory holds.
  const double height =
      experiments::profile_grid_height(m.geometry.resting_height, m.particles.alpha);
  for (auto [key, value] : {std::pair{"output.bin_width", m.output.bin_width},
                            std::pair{"output.variance_bin_width", m.output.variance_bin_width}}) {
    if (!(value <= height) || !(height / value <= 1.0e7))
      throw ManifestError(source_name + ": " + key + " = " + format_float(value) +
                          ": expected a width between " + sci(height / 1.0e7) + " and " +
                          format_float(height) + " (the profile grid's height, " +
                          experiments::kProfileGridRule + ", in at most 1e7 bins)");
  }
  if (!std::isfinite(m.geometry.length) || !std::isfinite(m.geometry.width) ||
      !std::isfinite(m.geometry.resting_height))
    throw ManifestError(source_name + ": geometry: lengths must be finite");

  // A flowing run's summary averages its profile samples over the final window: with no
  // samples, or a window too short to hold one, the whole run would be simulated and then
  // fail (issue 28). average_window = 0 averages every sample.
  if (m.run.duration > 0.0 && !(m.output.profile_every > 0.0))
    throw ManifestError(source_name +
                        ": output.profile_every = " + format_float(m.output.profile_every) +
                        ": a run that flows needs profile samples for its summary (expected a "
                        "time > 0, at most run.duration = " +
                        format_float(m.run.duration) + ")");
  if (m.output.average_window != 0.0 && !(m.output.average_window >= m.run.dt))
    throw ManifestError(
        source_name + ": output.average_window = " + format_float(m.output.average_window) +
        ": expected 0 (every sample) or at least one step, run.dt = " + format_float(m.run.dt));
}

}  // namespace chute::provenance
