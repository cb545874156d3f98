#include "provenance/run/start_check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/neighbor_list.hpp"
#include "core/simulation.hpp"
#include "core/state_check.hpp"
#include "provenance/manifest/keys.hpp"

namespace chute::provenance {
namespace {

// Sides and heights of a start, in fine diameters: far beyond any pile Chute can simulate.
constexpr double kMaxSide = 1.0e5;
// Base area per atom, in fine diameters squared: a chute's atoms cover its base (the rough
// base alone has about one per d^2), and the engine's neighbour grids have a cell per d^2
// of base, so a nearly empty box would exhaust memory before the first step.
constexpr double kMaxBaseAreaPerAtom = 100.0;

std::string g(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

// The pair with a mobile member overlapping by more than kMaxStartOverlap of the smaller
// diameter, as (index a, index b, fraction); of equal overlaps, the lowest indices.
struct Overlap {
  std::size_t a = 0, b = 0;
  double fraction = 0.0;
};

// Found among the candidates of the engine's own neighbour search (per-species grids, so a
// fine atom looks at its neighbours, not at every atom of 27 coarse-sized cells): every
// pair closer than r_a + r_b + skin is one, so every overlapping pair is. Frozen pairs are
// not candidates: a rough base may interpenetrate. The reader has put every centre in the
// box and checked its sides against the interaction range, and check_start_state has
// bounded the base area per atom, which the search's grids need.
std::optional<Overlap> worst_overlap(const core::Particles& p, const core::Box& box) {
  core::NeighborList list;
  list.build(p, box, core::SimulationParams{}.skin);
  std::optional<Overlap> worst;
  for (const core::CandidatePair& c : list.pairs()) {
    const std::size_t n = std::min(c.i, c.j), m = std::max(c.i, c.j);
    core::Vec3 d = p.position[n] - p.position[m];
    d.x() -= box.lx * std::round(d.x() / box.lx);
    d.y() -= box.ly * std::round(d.y() / box.ly);
    const double overlap = p.radius[n] + p.radius[m] - d.norm();
    const double fraction = overlap / (2.0 * std::min(p.radius[n], p.radius[m]));
    if (!(fraction > kMaxStartOverlap)) continue;
    if (!worst || fraction > worst->fraction ||
        (fraction == worst->fraction && std::pair(n, m) < std::pair(worst->a, worst->b)))
      worst = Overlap{n, m, fraction};
  }
  return worst;
}

}  // namespace

void check_start_state(const core::State& s, const Manifest& m,
                       const std::filesystem::path& manifest_file) {
  const std::string where = manifest_file.string() + ": initial.lammps_data: ";
  auto refuse = [&](const std::string& why) { throw ManifestError(where + why); };
  auto atom = [&](std::size_t k) { return "atom " + std::to_string(s.particles.id[k] + 1); };
  const core::Particles& p = s.particles;

  if (!(s.box.lx <= kMaxSide) || !(s.box.ly <= kMaxSide))
    refuse("the box (" + g(s.box.lx) + " x " + g(s.box.ly) + ") is larger than " + g(kMaxSide) +
           " fine diameters");
  const double area_per_atom =
      s.box.lx * s.box.ly / static_cast<double>(std::max<std::size_t>(1, p.size()));
  if (!(area_per_atom <= kMaxBaseAreaPerAtom))
    refuse("the box (" + g(s.box.lx) + " x " + g(s.box.ly) + ") has " + g(area_per_atom) +
           " fine diameters squared of base per atom, more than " + g(kMaxBaseAreaPerAtom) +
           ": a chute's atoms cover its base (the rough base alone has about one per d^2)");
  std::size_t mobile = 0;
  const double alpha = m.particles.alpha;
  double m_min = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < p.size(); ++k) {
    const double d = 2.0 * p.radius[k];
    const bool coarse = p.species[k] == core::Species::coarse;
    // Chute's unit of length is the fine diameter: fines within +-50 % of 1, coarse within
    // +-50 % of particles.alpha (the manifest's size ratio).
    const double mean = coarse ? alpha : 1.0;
    if (!(d >= 0.5 * mean && d <= 1.5 * mean))
      refuse(atom(k) + " (" + (coarse ? "coarse" : "fine") + ") has diameter " + g(d) +
             ", expected " + g(0.5 * mean) + " to " + g(1.5 * mean) +
             " (lengths are in fine diameters; coarse ones near particles.alpha = " + g(alpha) +
             ")");
    const double density = p.mass[k] / core::sphere_mass(p.radius[k]);
    if (!(density >= kMinStartDensity && density <= kMaxStartDensity))
      refuse(atom(k) + " has density " + g(density) + ", expected " + g(kMinStartDensity) + " to " +
             g(kMaxStartDensity) + " (Chute's units take the material density as 1)");
    if (!(p.position[k].z() <= kMaxSide))
      refuse(atom(k) + " has its centre at z = " + g(p.position[k].z()) + ", above " + g(kMaxSide) +
             " fine diameters");
    if (!(p.position[k].z() >= 0.0))
      refuse(atom(k) + " has its centre at z = " + g(p.position[k].z()) +
             ", below the floor z = 0");
    if (!p.frozen[k]) {
      ++mobile;
      if (p.radius[k] - p.position[k].z() > kMaxStartOverlap * d)
        refuse(atom(k) + " overlaps the floor z = 0 by " +
               g((p.radius[k] - p.position[k].z()) / d) + " of its diameter, more than " +
               g(kMaxStartOverlap));
    }
    m_min = std::min(m_min, p.mass[k]);
  }
  if (mobile == 0) refuse("no atom is mobile (every type is in initial.frozen_types)");
  if (auto bad = core::first_unsound_particle(p, m.run.dt, 0.0)) {
    const auto k =
        static_cast<std::size_t>(std::find(p.id.begin(), p.id.end(), bad->id) - p.id.begin());
    refuse(atom(k) + ": " + bad->what);
  }
  if (auto o = worst_overlap(p, s.box))
    refuse(atom(o->a) + " and " + atom(o->b) + " overlap by " + g(o->fraction) +
           " of the smaller diameter, more than " + g(kMaxStartOverlap));
  // The stability limit of the real particles: the two lightest ones colliding.
  const StabilityLimit limit = stability_limit(m.contact, 0.5 * m_min);
  if (!(m.run.dt <= limit.dt_max))
    refuse("run.dt = " + format_float(m.run.dt) + " exceeds the stability limit t/50 = " +
           g(limit.dt_max) + " of the file's lightest particles (mass " + g(m_min) + ", the " +
           limit.shortest_by + " time t = " + g(limit.shortest_time) + ")");
}

}  // namespace chute::provenance
