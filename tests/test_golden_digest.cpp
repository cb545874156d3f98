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
#include "experiments/chute_setup.hpp"
#include "provenance/manifest/manifest.hpp"
#include "provenance/run/start_sources.hpp"
#include "support/agitated_pile.hpp"

using namespace chute;

namespace {

// Recorded at commit 63526a2 (g++ 12.2, -O3 -ffp-contract=off, x86-64).
constexpr const char* kAgitatedPileDigest =
    "0a88a075282f79709d16744812a65b198e16b356a306e067c28c65ed6416cea7";
constexpr const char* kTinyChuteDigest =
    "a3dafcb27b21d315b2ad7adddf856aa0aec26474772026a4c088e3ffcafc3202";

// The engine alone: the agitated alpha = 4 pile (support/agitated_pile.hpp) under tilted
// gravity, whose contacts open, slide and close from the first step.
std::string agitated_pile_digest() {
  core::State s = test::agitated_pile();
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
      "preset = \"tiny\"\n[particles]\nalpha = 4.0\nseed = 3\n[geometry]\nlength = 12.0\nwidth = "
      "10.0\n",
      "golden.toml");
  core::Simulation sim = provenance::settled_pile(m);  // the run's start source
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
