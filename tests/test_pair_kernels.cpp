// The pair phase's two paths (core/simulation.hpp PairKernel): the scalar fused loop and
// the batched SIMD one give the same digests, alone and alternating as the automatic
// choice tries them after every rebuild, on 1 and 2 threads. (The lanes themselves are
// compared with the scalar kernel bit for bit in test_contact_batch.cpp.)
#include <omp.h>
#include <catch2/catch.hpp>

#include <set>
#include <string>

#include "core/byte_pack.hpp"
#include "core/digest.hpp"
#include "core/particle_records.hpp"
#include "core/simulation.hpp"
#include "experiments/chute_setup.hpp"
#include "support/agitated_pile.hpp"

using namespace chute;

namespace {

core::SimulationParams params(core::PairKernel kernel) {
  core::SimulationParams p;
  p.gravity = experiments::chute_gravity(22.0);
  p.wall_z = 0.0;
  p.skin = 0.04;  // a rebuild every few dozen steps: many tunings, many switches
  p.pair_kernel = kernel;
  return p;
}

struct Outcome {
  std::string digest;
  std::uint64_t rebuilds = 0;
  std::set<bool> paths;  // the paths the evaluations used
};

Outcome run(core::PairKernel kernel, int threads, int steps) {
  omp_set_num_threads(threads);
  core::Simulation sim(test::agitated_pile(), params(kernel));
  sim.evaluate_forces();
  Outcome o;
  for (int s = 0; s < steps; ++s) {
    sim.advance(1);
    o.paths.insert(sim.stats().batched_pairs);
  }
  omp_set_num_threads(omp_get_num_procs());
  o.digest = core::to_hex(core::state_digest(sim.state()));
  o.rebuilds = sim.stats().neighbor_builds;
  return o;
}

}  // namespace

TEST_CASE("pair kernels: fused, batched and automatic give the same digest",
          "[core][determinism][pair-kernel]") {
  const Outcome fused = run(core::PairKernel::fused, 1, 300);
  CHECK(fused.rebuilds > 5);
  CHECK(fused.paths == std::set<bool>{false});
  for (int threads : {1, 2}) {
    INFO(threads << " threads");
    const Outcome batched = run(core::PairKernel::batched, threads, 300);
    CHECK(batched.paths == std::set<bool>{true});
    CHECK(batched.digest == fused.digest);
    // automatic alternates the two after every rebuild, then keeps one
    const Outcome automatic = run(core::PairKernel::automatic, threads, 300);
    CHECK(automatic.paths == std::set<bool>{false, true});
    CHECK(automatic.digest == fused.digest);
  }
}

TEST_CASE("pair kernels: the choice reaches the ranks with the other parameters",
          "[core][pair-kernel]") {
  for (auto kernel : {core::PairKernel::automatic, core::PairKernel::fused,
                      core::PairKernel::batched}) {
    const std::string bytes = core::pack_params(params(kernel));
    core::ByteReader in(bytes);
    CHECK(core::unpack_params(in).pair_kernel == kernel);
  }
}
