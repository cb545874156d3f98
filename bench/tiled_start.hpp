// The benchmark's own start source: a flowing chute of a large box for the settling cost of
// a small one. One tile of the pile is settled with softer, more dissipative contacts,
// stiffened to the timed model, copied side by side to the full box, tilted and flowed.
//
// A run's starts are `chute run`'s (provenance/run/start_sources.hpp; bench_engine --manifest
// uses them). This one exists because settling a 40 d x 40 d pile the run's way costs
// minutes per case on two cores, and a benchmark only needs a realistic flowing state
// that LAMMPS can read back (bench/engine_vs_lammps.sh writes it as a data file).
#pragma once

#include <cstdint>

#include "core/state.hpp"
#include "experiments/chute_setup.hpp"

namespace chute::bench {

struct TiledStart {
  double alpha = 2.0, fc = 0.5, length = 40.0, width = 40.0, height = 20.0;
  std::uint64_t seed = 1;
  double coverage = 0.28;      // base area under frozen coarse spheres
  int tile_x = 1, tile_y = 1;  // settle one tile of the box, then copy it
  double settle_time = 20.0;   // cap on the settling of the tile (time units)
  // Settling uses 10x softer contacts and a 3x larger step (as the demo preset) and more
  // dissipative ones (e = 0.3): the blocks fall ~10 d and ring down in a few time units
  // instead of tens. Switching to the timed model at the tilt releases the soft overlaps
  // (~1e-4 d) as a jiggle of ~0.05 d/tau, which the flow absorbs.
  double settle_k_n = 2.0e4, settle_dt = 1.5e-4, settle_e = 0.3;
  std::uint64_t flow = 1000;  // tilted steps before the start is taken
};

// The flowing state, under `model` (the timed contact law, dt and angle). Progress goes
// to stderr.
core::State build_tiled_start(const TiledStart& spec, const experiments::ChuteModel& model);

}  // namespace chute::bench
