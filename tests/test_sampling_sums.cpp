// experiments/sampling_sums.hpp: profile and kinetic-energy samples from exact sums, the
// same bits for any partition of the particles (the ranks') and any memory order, from the
// engine as from its state, and equal to the id-order samples up to their rounding.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "core/owned_sums.hpp"
#include "core/simulation.hpp"
#include "experiments/chute_setup.hpp"
#include "experiments/observables_energy.hpp"
#include "experiments/observables_sample.hpp"
#include "experiments/sampling_sums.hpp"
#include "support/agitated_pile.hpp"
#include "support/profile_bits.hpp"

using namespace chute;
using namespace chute::experiments;

namespace {

ProfileGrid grid_of(const core::State& s) {
  ProfileGrid g;
  g.z_min = 0.0;
  double top = 0.0;
  for (std::size_t k = 0; k < s.particles.size(); ++k)
    top = std::max(top, s.particles.position[k].z() + s.particles.radius[k]);
  g.z_max = top - 1.0;  // some volume above the grid: clipped_volume is summed too
  g.bin_width = 0.05;
  g.variance_bin_width = 0.5;
  return g;
}

// The particles at `indices` of s, in that order (permute takes any list of indices).
core::State subset(const core::State& s, const std::vector<std::size_t>& indices) {
  core::State out = s;
  out.particles.permute(indices);
  return out;
}

TimedProfile exact_of(const core::State& s, const ProfileGrid& g) {
  SegregationNormalizer n;
  return exact_profile_sample(sums_of(s), s.box, g, n, s.step, 0.0);
}

bool close_or_nan(const std::vector<double>& a, const std::vector<double>& b, double tol) {
  if (a.size() != b.size()) return false;
  for (std::size_t k = 0; k < a.size(); ++k) {
    if (std::isnan(a[k]) != std::isnan(b[k])) return false;
    if (!std::isnan(a[k]) && std::fabs(a[k] - b[k]) > tol * (1.0 + std::fabs(b[k]))) return false;
  }
  return true;
}

}  // namespace

TEST_CASE("exact-sum profiles agree with the id-order profiles up to rounding",
          "[sampling_sums]") {
  register_sampling_sums();
  const core::State s = test::agitated_pile();
  const ProfileGrid g = grid_of(s);
  SegregationNormalizer n;
  const TimedProfile plain = profile_sample(s, g, n, s.step, 0.0);
  const TimedProfile exact = exact_of(s, g);
  // a few thousand terms per bin: the id-order sums' rounding is far below 1e-12
  CHECK(close_or_nan(exact.profile.phi, plain.profile.phi, 1e-12));
  CHECK(close_or_nan(exact.profile.phi_c, plain.profile.phi_c, 1e-12));
  CHECK(close_or_nan(exact.profile.vx, plain.profile.vx, 1e-12));
  CHECK(close_or_nan(exact.profile.var_fine, plain.profile.var_fine, 1e-10));
  CHECK(close_or_nan(exact.profile.var_coarse_xyz[2], plain.profile.var_coarse_xyz[2], 1e-10));
  CHECK(exact.profile.clipped_volume > 0.0);
  CHECK(exact.profile.clipped_volume == Approx(plain.profile.clipped_volume).epsilon(1e-12));
  CHECK(exact.segregation.flow_height == plain.segregation.flow_height);
  CHECK(exact.segregation.index == Approx(plain.segregation.index).epsilon(1e-12));
  // the sums are not the id-order sums: somewhere a last bit differs
  CHECK_FALSE(test::same_profile_bits(exact.profile, plain.profile));
}

TEST_CASE("exact-sum profiles have the same bits for any split and order of the particles",
          "[sampling_sums]") {
  register_sampling_sums();
  const core::State s = test::agitated_pile();
  const ProfileGrid g = grid_of(s);
  const TimedProfile whole = exact_of(s, g);

  std::vector<std::size_t> reversed(s.particles.size());
  std::iota(reversed.rbegin(), reversed.rend(), std::size_t{0});
  const TimedProfile backwards = exact_of(subset(s, reversed), g);
  CHECK(test::same_profile_bits(backwards.profile, whole.profile));
  CHECK(backwards.segregation.index == whole.segregation.index);

  // Three "ranks" holding every third particle: their sums added are the whole's.
  SegregationNormalizer n;
  const auto three_ranks = [&](const std::string& name, const std::string& args) {
    std::vector<core::ExactSum> total;
    for (std::size_t r = 0; r < 3; ++r) {
      std::vector<std::size_t> mine;
      for (std::size_t k = r; k < s.particles.size(); k += 3) mine.push_back(k);
      const core::State part = subset(s, mine);
      const std::vector<core::ExactSum> sums =
          core::find_owned_sums(name)(part.particles, part.particles.size(), part.box, args);
      if (total.empty()) total.assign(sums.size(), core::ExactSum{});
      REQUIRE(sums.size() == total.size());
      for (std::size_t k = 0; k < sums.size(); ++k) total[k] += sums[k];
    }
    return total;
  };
  const TimedProfile split = exact_profile_sample(three_ranks, s.box, g, n, s.step, 0.0);
  CHECK(test::same_profile_bits(split.profile, whole.profile));
  CHECK(split.segregation.com_coarse == whole.segregation.com_coarse);
}

TEST_CASE("exact-sum samples from the engine are those from its state, to the bit",
          "[sampling_sums]") {
  register_sampling_sums();
  core::SimulationParams params;
  params.gravity = chute_gravity(22.0);
  params.wall_z = 0.0;
  core::Simulation sim(test::agitated_pile(), params);
  sim.evaluate_forces();
  sim.advance(200);
  const core::State st = sim.state();
  const ProfileGrid g = grid_of(st);
  SegregationNormalizer a, b;
  const TimedProfile from_engine = exact_profile_sample(sums_of(sim), sim.box(), g, a, 200, 0.0);
  const TimedProfile from_state = exact_profile_sample(sums_of(st), st.box, g, b, 200, 0.0);
  CHECK(test::same_profile_bits(from_engine.profile, from_state.profile));
  const KineticEnergySample e_engine = exact_kinetic_energy(sums_of(sim), 200, 0.0);
  const KineticEnergySample e_state = exact_kinetic_energy(sums_of(st), 200, 0.0);
  CHECK(e_engine.translational == e_state.translational);
  CHECK(e_engine.rotational == e_state.rotational);
  CHECK(sim.kinetic_energy_exact() == e_engine.translational + e_engine.rotational);
  const KineticEnergySample plain = kinetic_energy(st.particles, 200, 0.0);
  CHECK(e_engine.translational == Approx(plain.translational).epsilon(1e-13));
  CHECK(e_engine.rotational == Approx(plain.rotational).epsilon(1e-13));
}

TEST_CASE("the engine refuses sums no one registered, naming them", "[sampling_sums]") {
  core::Simulation sim(test::agitated_pile(), core::SimulationParams{});
  CHECK_THROWS_WITH(sim.owned_sums("no.such.sums"), Catch::Contains("no.such.sums"));
}
