// Engine throughput: particle-steps per second of a flowing chute with 1, 2, ... threads.
//
//   bench_engine --data state.data [--steps N] [--threads 1,2]      time a given state
//   bench_engine --manifest M.toml [--steps N] ...      time the start `chute run` makes
//   bench_engine --alpha 2 --fc 0.5 --length 40 --width 40 --height 20 --tile 4x4
//                [--settle T] [--flow N] [-o DIR] ...   build one first (bench/tiled_start)
//   --phases: also print the seconds spent in each phase of the step (PHASES line)
//   mpirun -np P bench_engine --data state.data --threads 1   the same over P ranks, with a
//                COMM line: messages, bytes and time in communication per rank and step
//
// A thin client of the run pipeline: it picks a start source (a data file, a manifest's
// settled pile, or the benchmark's tiled pile) and times the bare engine on it, with no
// recorders. The model is the paper's (contact defaults, dt 5e-5, 22 degrees) unless
// overridden, or the manifest's; it must match the in.chute the state is run with in LAMMPS
// (bench/engine_vs_lammps.sh), and -o writes both from the same model.
// Every thread count starts from the same state, and the final digests are compared: the
// trajectory must not depend on the thread count. Output lines starting with "RESULT" are
// for scripts: `RESULT ranks=1 threads=1 particles=20482 steps=2000 seconds=8.1 rate=5.06e6`.
// Under an MPI launcher rank 0 times the engine over all ranks (the others follow it, as
// `chute` does), so the digests of every P and T can be compared too.
#include <omp.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench_ranks.hpp"
#include "core/contact_batch.hpp"
#include "core/digest.hpp"
#include "core/simulation.hpp"
#include "experiments/chute_setup.hpp"
#include "experiments/lammps_model.hpp"
#include "provenance/manifest/manifest.hpp"
#include "provenance/manifest/manifest_adapters.hpp"
#include "provenance/run/start_sources.hpp"
#include "storage/lammps_data.hpp"
#include "storage/lammps_input.hpp"
#include "tiled_start.hpp"

using namespace chute;

namespace {

struct Options {
  std::string data;      // read the start from here; else build a pile
  std::string manifest;  // or: the settled pile of this manifest, under its model
  std::uint64_t steps = 2000;
  std::vector<int> threads{1, 2};
  experiments::ChuteModel model;  // the timed model: contact defaults, dt 5e-5, 22 degrees
  bench::TiledStart tiled;        // building
  std::string out_dir;            // write the start as state.data + in.chute here
  bool prepare_only = false;      // build and write, time nothing
  bool phases = false;            // also print seconds per phase (a clock read per phase)
  std::optional<double> skin;     // the Verlet skin, else the engine's default (speed only)
  bool fixed_skin = false;        // keep the outer skin at `skin` (no adaptation; speed only)
  core::PairKernel pair_kernel = core::PairKernel::automatic;  // speed only
};

[[noreturn]] void usage(const char* why) {
  std::fprintf(
      stderr,
      "bench_engine: %s\n"
      "usage: bench_engine (--data FILE | --manifest FILE | --alpha A --fc F --length L --width W "
      "--height H [--tile KXxKY] [--coverage C] [--settle T] [--flow N] [--seed S] "
      "[-o DIR] [--prepare-only])\n"
      "                    [--steps N] [--threads 1,2] [--angle DEG] [--dt DT] "
      "[--kn KN] [--skin S] [--fixed-skin] [--pair-kernel auto|fused|batched] [--phases]\n",
      why);
  std::exit(2);
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage(("missing value after " + a).c_str());
      return argv[++i];
    };
    if (a == "--data")
      o.data = value();
    else if (a == "--manifest")
      o.manifest = value();
    else if (a == "--steps")
      o.steps = std::stoull(value());
    else if (a == "--angle")
      o.model.angle_deg = std::stod(value());
    else if (a == "--dt")
      o.model.dt = std::stod(value());
    else if (a == "--kn")
      o.model.contact.k_n = std::stod(value());
    else if (a == "--skin")
      o.skin = std::stod(value());
    else if (a == "--fixed-skin")
      o.fixed_skin = true;
    else if (a == "--pair-kernel") {
      const std::string k = value();
      if (k == "auto")
        o.pair_kernel = core::PairKernel::automatic;
      else if (k == "fused")
        o.pair_kernel = core::PairKernel::fused;
      else if (k == "batched")
        o.pair_kernel = core::PairKernel::batched;
      else
        usage("--pair-kernel takes auto, fused or batched");
    }
    else if (a == "--alpha")
      o.tiled.alpha = std::stod(value());
    else if (a == "--fc")
      o.tiled.fc = std::stod(value());
    else if (a == "--length")
      o.tiled.length = std::stod(value());
    else if (a == "--width")
      o.tiled.width = std::stod(value());
    else if (a == "--height")
      o.tiled.height = std::stod(value());
    else if (a == "--seed")
      o.tiled.seed = std::stoull(value());
    else if (a == "--settle")
      o.tiled.settle_time = std::stod(value());
    else if (a == "--coverage")
      o.tiled.coverage = std::stod(value());
    else if (a == "--tile") {
      const std::string t = value();
      const auto x = t.find('x');
      if (x == std::string::npos) usage("--tile takes KXxKY, e.g. 4x4");
      o.tiled.tile_x = std::stoi(t.substr(0, x));
      o.tiled.tile_y = std::stoi(t.substr(x + 1));
    } else if (a == "--flow")
      o.tiled.flow = std::stoull(value());
    else if (a == "-o")
      o.out_dir = value();
    else if (a == "--prepare-only")
      o.prepare_only = true;
    else if (a == "--phases")
      o.phases = true;
    else if (a == "--threads") {
      o.threads.clear();
      std::stringstream list(value());
      for (std::string t; std::getline(list, t, ',');) o.threads.push_back(std::stoi(t));
    } else
      usage(("unknown option " + a).c_str());
  }
  if (o.threads.empty()) usage("--threads needs at least one count");
  return o;
}

// The start and the model it is timed under, from the source the options pick. A
// manifest's start is the one `chute run` records at its flow start; its model replaces
// the command line's.
core::State start_state(Options& o) {
  if (!o.manifest.empty()) {
    const provenance::Manifest m = provenance::load_manifest(o.manifest);
    o.model = provenance::chute_model(m);
    if (!m.initial.lammps_data.empty())
      throw std::invalid_argument(o.manifest +
                                  ": initial.lammps_data: use --data FILE for a data-file start");
    return provenance::settled_pile(m).state();
  }
  if (!o.data.empty()) return storage::read_lammps_data(o.data, {});
  return bench::build_tiled_start(o.tiled, o.model);
}

// Over ranks, what the timed steps moved, per rank and step (averages over the ranks),
// and the time the ranks spent in communication (waiting for slower peers included): the
// COMM line. Messages are the exchanges' point-to-point ones (8 per step once every rank
// has 8 neighbours, whatever P; a rebuild adds one more exchange); the reductions are the
// integer maxima and sums, each one collective; the counts exclude the two rank_totals
// calls around the steps.
void print_comm(const core::Simulation& sim, const core::Simulation::RankTotals& a,
                const core::Simulation::RankTotals& b, std::uint64_t steps, double seconds,
                std::uint64_t builds_before) {
  const double per = static_cast<double>(steps) * sim.ranks();
  // each rank_totals call makes one sum and three maxima, counted by the next
  constexpr double kTotalsReductions = 4;
  std::printf(
      "COMM ranks=%d neighbours=%zu messages_per_rank_step=%.3f bytes_per_rank_step=%.0f "
      "all_to_all=%llu reductions_per_rank_step=%.3f rebuilds=%llu comm_seconds_per_rank=%.3f "
      "comm_share=%.1f%% ghosts_per_rank=%.0f overlapped_updates=%llu\n",
      sim.ranks(), sim.stats().neighbour_ranks,
      static_cast<double>(b.messages - a.messages) / per,
      static_cast<double>(b.exchange_bytes - a.exchange_bytes) / per,
      static_cast<unsigned long long>((b.all_to_all - a.all_to_all) / sim.ranks()),
      (static_cast<double>(b.reductions - a.reductions) - kTotalsReductions * sim.ranks()) / per,
      static_cast<unsigned long long>(sim.stats().neighbor_builds - builds_before),
      1e-9 * static_cast<double>(b.comm_nanoseconds - a.comm_nanoseconds) / sim.ranks(),
      100.0 * 1e-9 * static_cast<double>(b.comm_nanoseconds - a.comm_nanoseconds) / sim.ranks() /
          seconds,
      static_cast<double>(b.ghosts) / sim.ranks(),
      static_cast<unsigned long long>(sim.stats().overlapped_updates));
}

}  // namespace

int lead(int argc, char** argv) {
  try {
    Options o = parse(argc, argv);
    core::State start = start_state(o);
    if (!o.out_dir.empty()) {
      const std::filesystem::path dir(o.out_dir);
      std::filesystem::create_directories(dir);
      storage::write_lammps_data(dir / "state.data", start, "bench_engine start");
      const experiments::LammpsModel m = experiments::lammps_model(
          experiments::simulation_params(o.model, /*tilted=*/true), o.model.angle_deg);
      storage::LammpsInputOptions lo;
      lo.steps = o.steps;
      lo.thermo_every = o.steps;
      storage::write_lammps_input(dir / "in.chute", m, lo);
      // Time what LAMMPS will run: the file's state, contacts fresh.
      start = storage::read_lammps_data(dir / "state.data", {});
    }
    if (o.prepare_only) return 0;
    // Contacts start fresh as in LAMMPS's run of the data file; a manifest's settled pile
    // keeps its histories, as `chute run` does at the tilt.
    if (o.manifest.empty() || !o.out_dir.empty()) {
      start.pair_history.clear();
      start.wall_history.clear();
    }
    const std::size_t n = start.particles.size();
    std::optional<core::Digest> first;
    for (int t : o.threads) {
      omp_set_num_threads(t);
      core::SimulationParams params = experiments::simulation_params(o.model, /*tilted=*/true);
      if (o.skin) params.skin = *o.skin;
      params.adapt_skin = !o.fixed_skin;
      params.pair_kernel = o.pair_kernel;
      core::Simulation sim(start, params);
      sim.evaluate_forces();  // as LAMMPS's setup, outside the timed loop as there
      sim.time_phases(o.phases);
      const bool ranked = sim.ranks() > 1;
      const core::Simulation::RankTotals before = ranked ? sim.rank_totals() : core::Simulation::RankTotals{};
      const auto builds = sim.stats().neighbor_builds;
      const auto t0 = std::chrono::steady_clock::now();
      const std::clock_t c0 = std::clock();
      sim.advance(o.steps);
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (ranked) print_comm(sim, before, sim.rank_totals(), o.steps, s, builds);
      // CPU share of the threads: well below 100% means other work took the cores.
      const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC / (s * t);
      const core::Digest d = core::state_digest(sim.state());
      const bool same = !first || *first == d;
      if (!first) first = d;
      const double rate = static_cast<double>(n) * static_cast<double>(o.steps) / s;
      std::printf(
          "RESULT ranks=%d threads=%d particles=%zu steps=%llu seconds=%.3f rate=%.4g cpu=%.0f%% "
          "neighbor_builds=%llu inner_builds=%llu inner_skin=%.3g outer_skin=%.3g candidates=%zu "
          "touching=%zu "
          "pair_kernel=%s simd=%s digest=%s%s\n",
          sim.ranks(), t, n, static_cast<unsigned long long>(o.steps), s, rate, 100.0 * cpu,
          static_cast<unsigned long long>(sim.stats().neighbor_builds),
          static_cast<unsigned long long>(sim.stats().inner_builds), sim.stats().inner_skin,
          sim.stats().outer_skin,
          sim.stats().candidate_pairs,
          sim.stats().touching_pairs, sim.stats().batched_pairs ? "batched" : "fused",
          core::simd_in_use(), core::to_hex(d).substr(0, 16).c_str(),
          same ? "" : " DIFFERS");
      if (o.phases) {
        const auto& ph = sim.stats().phase_seconds;
        std::printf("PHASES threads=%d integrate=%.3f neighbor=%.3f pairs=%.3f gather=%.3f\n", t,
                    ph.integrate, ph.neighbor, ph.pairs, ph.gather);
      }
      std::fflush(stdout);
      if (!same) return 1;
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_engine: %s\n", e.what());
    return 1;
  }
}

int main(int argc, char** argv) {
  return bench::run_on_ranks(argc, argv, lead);
}
