// Bytes the ranks exchange per step, counted in the communicator (core::CommCounters), on a
// bidisperse pile built here, run under mpirun -np P (alone: one rank, nothing exchanged).
//
//   mpirun -np 2 bench_halo [--alpha 8] [--fc 0.5] [--length 40] [--width 20] [--height 16]
//                           [--settle 2000] [--steps 1000] [--threads 1]
//
// The pile falls from its loose lattices for --settle steps (not counted), is tilted to 22
// degrees, and is then run for --steps steps; the counters are read before and after, so the
// figures are those of the steps alone: halo updates every step, plus migrants and fresh
// ghosts at the rebuilds among them. One "RESULT" line for scripts:
// `RESULT ranks=2 particles=... owned=... ghosts=... steps=... rebuilds=... bytes_per_step=...
// rebuild_bytes=...` (rebuild_bytes: the exchange of the engine's first rebuild, ghost records)
// (ghosts: summed over ranks, at the end; bytes: all ranks' sends to other ranks, per step;
// exchanges, their point-to-point messages and integer reductions: per rank and step;
// all_to_all: the migrations that fell back to one; neighbours: the leader's).
#include <omp.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "bench_ranks.hpp"
#include "core/simulation.hpp"
#include "experiments/chute_pile.hpp"
#include "experiments/chute_setup.hpp"

using namespace chute;

namespace {

struct Options {
  double alpha = 8.0, fc = 0.5, length = 40.0, width = 20.0, height = 16.0;
  std::uint64_t settle = 2000, steps = 1000;
  int threads = 1;
};

[[noreturn]] void usage(const std::string& why) {
  std::fprintf(stderr,
               "bench_halo: %s\nusage: bench_halo [--alpha A] [--fc F] [--length L] [--width W] "
               "[--height H] [--settle N] [--steps N] [--threads T]\n",
               why.c_str());
  std::exit(2);
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) usage(a + " needs a value");
    const char* v = argv[++i];
    char* end = nullptr;
    const double x = std::strtod(v, &end);
    if (end == v || *end != '\0' || !(x >= 0)) usage(a + " " + v + ": expected a number >= 0");
    if (a == "--alpha") o.alpha = x;
    else if (a == "--fc") o.fc = x;
    else if (a == "--length") o.length = x;
    else if (a == "--width") o.width = x;
    else if (a == "--height") o.height = x;
    else if (a == "--settle") o.settle = static_cast<std::uint64_t>(x);
    else if (a == "--steps") o.steps = static_cast<std::uint64_t>(x);
    else if (a == "--threads") o.threads = static_cast<int>(x);
    else usage("unknown option " + a);
  }
  if (o.threads < 1 || o.steps < 1) usage("--threads and --steps must be at least 1");
  return o;
}

int lead(const Options& o) {
  experiments::PileSpec spec;
  spec.alpha = o.alpha;
  spec.coarse_mass_fraction = o.fc;
  spec.length = o.length;
  spec.width = o.width;
  spec.resting_height = o.height;
  core::State start = experiments::build_pile(spec).state;
  core::SimulationParams p;
  p.gravity = experiments::chute_gravity(0.0);
  p.wall_z = 0.0;
  core::Simulation sim(start, p);
  // the constructor's rebuild: ghost records with their histories (a rebuild's bytes; its
  // migrants are none, each rank having kept its own particles of the initial state)
  const auto built = sim.rank_totals();
  sim.evaluate_forces();
  sim.advance(o.settle);
  p.gravity = experiments::chute_gravity(22.0);
  sim.set_params(p);
  const auto before = sim.rank_totals();
  const auto builds = sim.stats().neighbor_builds;
  const auto t0 = std::chrono::steady_clock::now();
  sim.advance(o.steps);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto after = sim.rank_totals();
  const double n = static_cast<double>(o.steps);
  std::printf(
      "RESULT ranks=%d threads=%d particles=%zu owned=%llu ghosts=%llu steps=%llu rebuilds=%llu "
      "bytes_per_step=%.0f rebuild_bytes=%llu exchanges_per_rank_step=%.3f reductions_per_rank_step=%.3f "
      "messages_per_rank_step=%.3f all_to_all=%llu neighbours=%zu seconds=%.3f\n",
      sim.ranks(), o.threads, start.particles.size(), (unsigned long long)after.owned,
      (unsigned long long)after.ghosts, (unsigned long long)o.steps,
      (unsigned long long)(sim.stats().neighbor_builds - builds),
      static_cast<double>(after.exchange_bytes - before.exchange_bytes) / n,
      (unsigned long long)built.exchange_bytes,
      static_cast<double>(after.exchanges - before.exchanges) / n / sim.ranks(),
      static_cast<double>(after.reductions - before.reductions) / n / sim.ranks(),
      static_cast<double>(after.messages - before.messages) / n / sim.ranks(),
      (unsigned long long)((after.all_to_all - before.all_to_all) / sim.ranks()),
      sim.stats().neighbour_ranks, seconds);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return bench::run_on_ranks(argc, argv, [](int argc, char** argv) {
    const Options o = parse(argc, argv);
    omp_set_num_threads(o.threads);
    try {
      return lead(o);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "bench_halo: %s\n", e.what());
      return 1;
    }
  });
}
