// Golden digests: the exact state digest of two small fixed systems, committed here.
//
// Every published run's bits rest on the engine's arithmetic (contact law, integrator,
// gather order), the pile builder and the settling schedule. The determinism tests compare
// runs with each other; these compare with a value recorded when the code was known good,
// so a change of arithmetic can never land unnoticed. A deliberate change updates the
// values below and says why in the commit message and the README ("Determinism").
#include <catch2/catch.hpp>

#include <string>

#include "core/digest.hpp"
#include "core/rng.hpp"
#include "core/simulation.hpp"
#include "experiments/chute_pile.hpp"
#include "experiments/chute_setup.hpp"
#include "provenance/manifest.hpp"

using namespace chute;

namespace {

// Recorded at commit 63526a2 (g++ 12.2, -O3 -ffp-contract=off, x86-64).
constexpr const char* kAgitatedPileDigest = "0a88a075282f79709d16744812a65b198e16b356a306e067c28c65ed6416cea7";
constexpr const char* kTinyChuteDigest = "a3dafcb27b21d315b2ad7adddf856aa0aec26474772026a4c088e3ffcafc3202";

// The engine alone: an alpha = 4 pile with radii swollen 12 % and random velocities and
// spins under tilted gravity, so contacts open, slide and close from the first step.
std::string agitated_pile_digest() {
  experiments::PileSpec spec;
  spec.alpha = 4.0;
  spec.coarse_mass_fraction = 0.5;
  spec.length = 24.0;
  spec.width = 20.0;
  spec.resting_height = 6.0;
  spec.seed = 11;
  core::State s = experiments::build_pile(spec).state;
  auto& p = s.particles;
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (p.frozen[k]) continue;
    p.radius[k] *= 1.12;
    p.mass[k] = core::sphere_mass(p.radius[k]);
    for (int c = 0; c < 3; ++c) {
      p.velocity[k][c] = core::uniform(-0.5, 0.5, 5, p.id[k], core::Purpose::test, c);
      p.angular_velocity[k][c] = core::uniform(-2, 2, 5, p.id[k], core::Purpose::test, 3 + c);
    }
  }
  core::SimulationParams params;
  params.gravity = experiments::chute_gravity(22.0);
  params.wall_z = 0.0;
  core::Simulation sim(s, params);
  sim.evaluate_forces();
  sim.advance(400);
  return core::to_hex(core::state_digest(sim.state()));
}

// The manifest path: the tiny preset at alpha = 4, built, settled, tilted and flowed for
// 2000 steps exactly as `chute run` does before its first checkpoint.
std::string tiny_chute_digest() {
  const provenance::Manifest m = provenance::parse_manifest(
      "preset = \"tiny\"\n[particles]\nalpha = 4.0\nseed = 3\n[geometry]\nlength = 12.0\nwidth = 10.0\n", "golden.toml");
  experiments::Pile pile = experiments::build_pile(experiments::pile_spec(m));
  core::Simulation sim(pile.state, experiments::simulation_params(m, /*tilted=*/false));
  sim.evaluate_forces();
  experiments::settle(sim, m, pile.blocks.fine + pile.blocks.coarse);
  sim.set_params(experiments::simulation_params(m, /*tilted=*/true));
  sim.advance(2000);
  return core::to_hex(core::state_digest(sim.state()));
}

}  // namespace

TEST_CASE("the engine's golden digest has not moved", "[golden]") {
  const std::string digest = agitated_pile_digest();
  INFO("agitated alpha-4 pile after 400 steps: " << digest);
  CHECK(digest == kAgitatedPileDigest);
}

TEST_CASE("the tiny chute's golden digest has not moved", "[golden]") {
  const std::string digest = tiny_chute_digest();
  INFO("tiny alpha-4 chute, settled, tilted, 2000 steps: " << digest);
  CHECK(digest == kTinyChuteDigest);
}
