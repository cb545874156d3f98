#include "provenance/manifest/presets.hpp"

#include <algorithm>
#include <stdexcept>

namespace chute::provenance {
namespace {

// The paper's material (Methods): restitution 0.9, sliding friction 0.5, tangential
// stiffness 2k/7, no tangential damping (Silbert et al. 2001, model L3).
void add_paper_material(std::vector<PresetEntry>& e) {
  e.push_back({"contact.restitution", 0.9});
  e.push_back({"contact.friction", 0.5});
  e.push_back({"contact.k_t_ratio", 2.0 / 7.0});
  e.push_back({"contact.tangential_damping", 0.0});
  e.push_back({"particles.size_spread", 0.10});
  e.push_back({"geometry.base_coarse_coverage", 0.28});
  e.push_back({"run.angle_deg", 22.0});
}

// The study itself. alpha and f_c are its two variables and stay the manifest's choice.
std::vector<PresetEntry> paper(double alpha) {
  std::vector<PresetEntry> e;
  add_paper_material(e);
  // The paper's k = 3.8e5 m g/d with m = pi d^3/6 the fine mass; in these units (density
  // 1, so the spring constant is per unit of m g/d with m = 1) that is 3.8e5 * pi/6 = 2e5.
  e.push_back({"contact.k_n", 2.0e5});
  // "50d for alpha = 2 and 4, doubled to 100d for alpha = 6 and 8"; a ratio between the
  // paper's values takes the box of the nearer one below 5 or at/above it.
  e.push_back({"geometry.length", alpha < 5.0 ? 50.0 : 100.0});
  e.push_back({"geometry.width", 50.0});
  e.push_back({"geometry.resting_height", 100.0});
  e.push_back({"run.dt", 5.0e-5});
  e.push_back({"run.duration", 2.0e4});
  e.push_back({"run.checkpoint_every", 500.0});
  // Not stated in the paper: a 100d pile falls and rings down within ~100 time units.
  e.push_back({"run.settle_max_time", 100.0});
  e.push_back({"output.profile_every", 200.0});
  e.push_back({"output.average_window", 2000.0});
  e.push_back({"output.bin_width", 0.01});
  e.push_back({"output.kinetic_energy_every", 1.0});
  // "Flowing configurations were saved every 2e2 tau_0"; compressed, they are ~3e5 rows.
  e.push_back({"output.snapshot_every", 200.0});
  e.push_back({"output.snapshot_compress", true});
  return e;
}

// A steady segregating flow to watch on a 2-core machine in under ten minutes: alpha 2,
// f_c 0.5, 12 x 8 base, resting height 20 -> 1104 fine + 138 coarse mobile particles.
// Where it departs from the paper, and why (each choice measured; issue 14):
//   - A homogeneous mixture, not the paper's coarse-on-fine stack: at alpha 2 the stack is
//     already what the flow produces (usual segregation), so its index barely moves. From
//     a mixture the coarse rise: the index climbs from 0.03 to 0.48 in 350 tau and phi_c(z)
//     grows a coarse-rich top and a fine-rich base.
//   - 25 degrees, not 22, for 350 tau, averaged over the last 100: the paper averages
//     steady flows, and this 20 d mixture has no steady flow that segregates at a lower
//     angle. Measured (8 x 6 base unless said): at 22 degrees it barely creeps
//     (manifests/demo_22deg.toml, surface speed ~0.5 d/tau); at 23 it stops within
//     20 tau; at 23.5 and 24 it creeps for ~30 tau, then accelerates as it segregates and
//     still does at 200 tau; a 12 d pile stops at 23 and 24 and accelerates at 25. At 25
//     degrees the 20 d pile accelerates for ~250 tau, then flows steadily: over
//     250 < t <= 350 the fitted kinetic energy changes by +1.3 % (this base) and +2.6 %
//     (8 x 6), H by +0.7 % and -0.3 % (the summary's test allows 5 % and 1 %). The old
//     demo (16 x 10 base, 200 tau) was averaged inside the acceleration, +4 % per 20 tau.
//     Past 350 tau the flow speeds up again as the segregation goes on (+5 % and +20 %
//     across 300 < t <= 400): a longer run would not be steady over its last 100 tau.
//   - A 12 x 8 base instead of 16 x 10: 60 % of the particles pay for the longer flow
//     within the budget (3.1e9 particle-steps); 8 d across is four coarse diameters, and
//     the 8 x 6 base behaved alike.
//   - Contacts 10x softer than the paper's (k_n 2e4) so that dt can be 3x larger (1.5e-4;
//     the t_c/50 limit is then 1.9e-4). The overlaps stay below 1e-3 d at this depth, so
//     the granular behaviour is that of hard spheres.
// The paper's values stay in `paper`.
std::vector<PresetEntry> demo() {
  std::vector<PresetEntry> e;
  add_paper_material(e);
  e.push_back({"particles.alpha", 2.0});
  e.push_back({"particles.coarse_mass_fraction", 0.5});
  e.push_back({"initial.layout", std::string("mixed")});
  e.push_back({"contact.k_n", 2.0e4});
  e.push_back({"geometry.length", 12.0});
  e.push_back({"geometry.width", 8.0});
  e.push_back({"geometry.resting_height", 20.0});
  e.push_back({"run.angle_deg", 25.0});
  e.push_back({"run.dt", 1.5e-4});
  e.push_back({"run.duration", 350.0});
  e.push_back({"run.checkpoint_every", 50.0});
  e.push_back({"run.settle_max_time", 40.0});
  e.push_back({"output.profile_every", 5.0});
  e.push_back({"output.average_window", 100.0});
  e.push_back({"output.bin_width", 0.01});
  e.push_back({"output.kinetic_energy_every", 0.1});
  e.push_back({"output.snapshot_every", 20.0});
  return e;
}

// For tests: ~220 fine + ~30 coarse mobile particles (8 x 6 base, resting height 8), one
// time unit of flow; soft contacts as in `demo` so a run takes well under a second.
std::vector<PresetEntry> tiny() {
  std::vector<PresetEntry> e;
  add_paper_material(e);
  e.push_back({"particles.alpha", 2.0});
  e.push_back({"particles.coarse_mass_fraction", 0.5});
  e.push_back({"contact.k_n", 2.0e4});
  e.push_back({"geometry.length", 8.0});
  e.push_back({"geometry.width", 6.0});
  e.push_back({"geometry.resting_height", 8.0});
  e.push_back({"run.dt", 1.5e-4});
  e.push_back({"run.duration", 1.0});
  e.push_back({"run.checkpoint_every", 0.5});
  e.push_back({"run.settle_max_time", 5.0});
  e.push_back({"output.profile_every", 0.25});
  e.push_back({"output.average_window", 0.5});
  e.push_back({"output.bin_width", 0.05});
  e.push_back({"output.kinetic_energy_every", 0.05});
  e.push_back({"output.snapshot_every", 0.0});
  return e;
}

struct Preset {
  std::string_view name;
  std::string_view summary;
};

// Sorted by name.
constexpr Preset kPresets[] = {
    {"demo", "alpha 2, f_c 0.5 mixed, ~1300 particles, 25 deg, 350 tau, steady over the last 100"},
    {"paper", "the paper's system: 50d x 50d base (100d x 50d for alpha >= 5), 100d deep"},
    {"tiny", "a few hundred particles, one time unit: for tests"},
};

}  // namespace

std::vector<std::string> preset_names() {
  std::vector<std::string> names;
  for (const auto& p : kPresets) names.emplace_back(p.name);
  return names;
}

bool is_preset(std::string_view name) {
  return std::any_of(std::begin(kPresets), std::end(kPresets),
                     [&](const Preset& p) { return p.name == name; });
}

std::string preset_summary(std::string_view name) {
  for (const auto& p : kPresets)
    if (p.name == name) return std::string(p.summary);
  return {};
}

std::vector<PresetEntry> preset_overrides(std::string_view name, double alpha) {
  if (name == "paper") return paper(alpha);
  if (name == "demo") return demo();
  if (name == "tiny") return tiny();
  std::string known;
  for (const auto& n : preset_names()) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown preset \"" + std::string(name) + "\" (known: " + known +
                              ")");
}

}  // namespace chute::provenance
