// The initial pile: composition, no overlaps, base coverage, and a settled packing.
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>

#include "core/simulation.hpp"
#include "experiments/chute_pile.hpp"
#include "experiments/chute_setup.hpp"

using namespace chute;

namespace {

double max_overlap(const core::State& s) {
  const auto& p = s.particles;
  double worst = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      if (p.frozen[i] && p.frozen[j]) continue;
      double dx = std::fabs(p.position[i].x() - p.position[j].x());
      double dy = std::fabs(p.position[i].y() - p.position[j].y());
      dx = std::min(dx, s.box.lx - dx);
      dy = std::min(dy, s.box.ly - dy);
      const double dz = p.position[i].z() - p.position[j].z();
      worst = std::max(worst, p.radius[i] + p.radius[j] - std::sqrt(dx * dx + dy * dy + dz * dz));
    }
  return worst;
}

}  // namespace

TEST_CASE("the pile has the requested f_c to within one coarse particle", "[experiments][pile]") {
  for (double alpha : {2.0, 4.0, 6.0}) {
    for (double fc : {0.1, 0.5, 0.8}) {
      experiments::PileSpec spec;
      spec.alpha = alpha;
      spec.coarse_mass_fraction = fc;
      spec.length = 30;
      spec.width = 30;
      spec.resting_height = 30;
      const auto n = experiments::block_counts(spec);
      REQUIRE(n.coarse > 0);
      const double a3 = alpha * alpha * alpha;
      const double one_coarse = a3 / (static_cast<double>(n.fine) + n.coarse * a3);
      INFO("alpha " << alpha << " f_c " << fc);
      CHECK(std::fabs(experiments::coarse_mass_fraction(n, alpha) - fc) <= one_coarse);
    }
  }
}

TEST_CASE("the built pile has no overlaps among mobile particles and a covered base",
          "[experiments][pile]") {
  experiments::PileSpec spec;
  spec.alpha = 4.0;
  spec.length = 20;
  spec.width = 16;
  spec.resting_height = 8;
  const auto pile = experiments::build_pile(spec);
  CHECK(max_overlap(pile.state) <= 0.0);
  const auto& p = pile.state.particles;
  double coarse_area = 0.0, smallest = 1e9, largest = 0.0;
  std::size_t mobile_fine = 0, mobile_coarse = 0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (p.frozen[k] && p.species[k] == core::Species::coarse)
      coarse_area += std::numbers::pi * p.radius[k] * p.radius[k];
    if (!p.frozen[k] && p.species[k] == core::Species::fine) {
      ++mobile_fine;
      smallest = std::min(smallest, 2 * p.radius[k]);
      largest = std::max(largest, 2 * p.radius[k]);
      CHECK(p.position[k].z() - p.radius[k] > pile.base_top);
    }
    if (!p.frozen[k] && p.species[k] == core::Species::coarse) ++mobile_coarse;
  }
  CHECK(mobile_fine == pile.blocks.fine);
  CHECK(mobile_coarse == pile.blocks.coarse);
  // base coverage ~28 % (the last coarse sphere overshoots by at most its own area)
  CHECK(coarse_area / (spec.length * spec.width) ==
        Approx(0.28).margin(std::numbers::pi * 2.2 * 2.2 / (spec.length * spec.width)));
  // diameters within +-10 % of the mean
  CHECK(smallest >= 0.9);
  CHECK(largest <= 1.1);
  CHECK(largest - smallest > 0.15);
}

namespace {

// Mean height of the mobile particles of one species.
double mean_height(const core::Particles& p, core::Species s) {
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t k = 0; k < p.size(); ++k)
    if (!p.frozen[k] && p.species[k] == s) {
      sum += p.position[k].z();
      ++n;
    }
  return sum / static_cast<double>(n);
}

}  // namespace

TEST_CASE("every layout places the same particles without overlaps, ids fines first",
          "[experiments][pile]") {
  for (double alpha : {1.0, 2.0, 4.0}) {
    experiments::PileSpec spec;
    spec.alpha = alpha;
    spec.coarse_mass_fraction = 0.5;
    spec.length = 16;
    spec.width = 12;
    spec.resting_height = 12;
    double stacked_gap = 0.0, inverted_gap = 0.0, mixed_gap = 0.0;
    for (auto layout : {experiments::Layout::stacked, experiments::Layout::inverted,
                        experiments::Layout::mixed}) {
      spec.layout = layout;
      const auto pile = experiments::build_pile(spec);
      const auto& p = pile.state.particles;
      CHECK(max_overlap(pile.state) <= 0.0);
      std::size_t fine = 0, coarse = 0;
      for (std::size_t k = 0; k < p.size(); ++k) {
        CHECK(p.id[k] == k);  // added in id order: base, then fines, then coarse
        if (p.frozen[k]) continue;
        CHECK(p.position[k].z() - p.radius[k] > pile.base_top);
        CHECK(p.position[k].x() >= 0.0);
        CHECK(p.position[k].x() < spec.length);
        if (p.species[k] == core::Species::fine) {
          ++fine;
          CHECK(k < pile.base_count + pile.blocks.fine);
        } else {
          ++coarse;
        }
      }
      CHECK(fine == pile.blocks.fine);
      CHECK(coarse == pile.blocks.coarse);
      const double gap =
          mean_height(p, core::Species::coarse) - mean_height(p, core::Species::fine);
      if (layout == experiments::Layout::stacked) stacked_gap = gap;
      if (layout == experiments::Layout::inverted) inverted_gap = gap;
      if (layout == experiments::Layout::mixed) mixed_gap = gap;
    }
    // Stacked: coarse well above; inverted: well below; mixed: centres of mass close,
    // within a tenth of the stacked separation.
    CHECK(stacked_gap > 2.0);
    CHECK(inverted_gap < -2.0);
    CHECK(std::fabs(mixed_gap) < 0.1 * stacked_gap);
  }
}

TEST_CASE("an unknown layout name is refused with the choices", "[experiments][pile]") {
  CHECK(experiments::parse_layout("mixed") == experiments::Layout::mixed);
  CHECK_THROWS_WITH(experiments::parse_layout("shuffled"),
                    Catch::Contains("\"stacked\", \"inverted\" or \"mixed\""));
}

TEST_CASE("the base as a variable: lattices of the asked spacing and layout, diameters of D, "
          "and the asked coarse coverage",
          "[experiments][pile]") {
  for (const auto layout : {experiments::BaseLayout::square, experiments::BaseLayout::hexagonal}) {
    experiments::PileSpec spec;
    spec.alpha = 4.0;
    spec.length = 30;
    spec.width = 12;
    spec.resting_height = 6;
    spec.base_diameter = 1.5;
    spec.base_layout = layout;
    spec.base_coarse_coverage = 0.0;  // the lattice alone
    const auto pile = experiments::build_pile(spec);
    const auto& p = pile.state.particles;
    const bool square = layout == experiments::BaseLayout::square;
    // Square: 20 x 8 sites of 1.5 x 1.5; hexagonal: 20 x 10 rows 1.2 apart (rounded to an
    // even count of the ideal 1.5 sqrt(3)/2 = 1.30), odd rows shifted by half a site.
    const double ax = 30.0 / 20.0, ay = square ? 12.0 / 8.0 : 12.0 / 10.0;
    std::size_t fines = 0;
    for (std::size_t k = 0; k < pile.base_count; ++k) {
      REQUIRE(p.frozen[k]);
      REQUIRE(p.species[k] == core::Species::fine);
      ++fines;
      const double d = 2.0 * p.radius[k];
      CHECK(d >= 1.5 * 0.9 - 1e-12);
      CHECK(d <= 1.5 * 1.1 + 1e-12);
      CHECK(p.position[k].z() == p.radius[k]);  // flat: resting on z = 0
      const double row = p.position[k].y() / ay;
      CHECK(row == Approx(std::round(row)).margin(1e-9));
      const double shift = (!square && static_cast<long>(std::lround(row)) % 2) ? 0.5 : 0.0;
      const double col = p.position[k].x() / ax - shift;
      CHECK(col == Approx(std::round(col)).margin(1e-9));
    }
    CHECK(fines == (square ? 160u : 200u));
  }
  // With coarse spheres on 40 % of a square lattice's area: that coverage, the fines under
  // them left out.
  experiments::PileSpec spec;
  spec.alpha = 4.0;
  spec.length = 30;
  spec.width = 12;
  spec.resting_height = 6;
  spec.base_layout = experiments::BaseLayout::square;
  spec.base_coarse_coverage = 0.4;
  const auto pile = experiments::build_pile(spec);
  double coarse_area = 0.0;
  for (std::size_t k = 0; k < pile.base_count; ++k)
    if (pile.state.particles.species[k] == core::Species::coarse)
      coarse_area += std::numbers::pi * std::pow(pile.state.particles.radius[k], 2);
  CHECK(coarse_area / (30.0 * 12.0) ==
        Approx(0.4).margin(std::numbers::pi * 2.2 * 2.2 / (30.0 * 12.0)));
  CHECK(max_overlap(pile.state) <= 0.0);
}
