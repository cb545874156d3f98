// Samples without a gather (output.summation = "exact"): over the ranks this binary was
// started with, the profile, segregation and kinetic-energy samples from each rank's exact
// sums have the bits of one process and of the gathered state, and moving them costs
// reductions only, no gathered byte. Run by CTest for the rank counts of the digest tests.
#include <catch2/catch.hpp>

#include "core/comm.hpp"
#include "core/simulation.hpp"
#include "experiments/chute_setup.hpp"
#include "experiments/sampling_sums.hpp"
#include "support/agitated_pile.hpp"
#include "support/profile_bits.hpp"

using namespace chute;
using namespace chute::experiments;

TEST_CASE("exact-sum samples over the ranks: one process's bits and no state gathered",
          "[mpi]") {
  const int ranks = core::world_comm()->size();
  // 24 x 24: sub-domains at least the ghost width (5.0) up to 4 x 4 ranks
  const core::State pile = test::agitated_pile(24.0, 24.0);
  core::SimulationParams params;
  params.gravity = chute_gravity(22.0);
  params.wall_z = 0.0;
  core::Simulation one(pile, params, core::serial_comm());
  core::Simulation many(pile, params, core::world_comm());
  for (core::Simulation* sim : {&one, &many}) {
    sim->evaluate_forces();
    sim->advance(150);
  }
  ProfileGrid g;
  g.z_max = 12.0;
  g.bin_width = 0.05;
  g.variance_bin_width = 0.5;
  SegregationNormalizer n_one, n_many, n_state;

  const core::Simulation::RankTotals before = many.rank_totals();
  const TimedProfile p_many = exact_profile_sample(sums_of(many), many.box(), g, n_many, 150, 0.0);
  const KineticEnergySample e_many = exact_kinetic_energy(sums_of(many), 150, 0.0);
  const double ke_many = many.kinetic_energy_exact();
  const core::Simulation::RankTotals after = many.rank_totals();
  INFO("ranks " << ranks);
  CHECK(after.gather_bytes == before.gather_bytes);
  if (ranks > 1) CHECK(after.reductions > before.reductions);

  const TimedProfile p_one = exact_profile_sample(sums_of(one), one.box(), g, n_one, 150, 0.0);
  const KineticEnergySample e_one = exact_kinetic_energy(sums_of(one), 150, 0.0);
  CHECK(test::same_profile_bits(p_many.profile, p_one.profile));
  CHECK(p_many.segregation.index == p_one.segregation.index);
  CHECK(e_many.translational == e_one.translational);
  CHECK(e_many.rotational == e_one.rotational);
  CHECK(ke_many == one.kinetic_energy_exact());

  const core::State st = many.state();
  const TimedProfile p_state = exact_profile_sample(sums_of(st), st.box, g, n_state, 150, 0.0);
  CHECK(test::same_profile_bits(p_state.profile, p_one.profile));
}
