// Engine throughput: particle-steps per second of a flowing chute with 1, 2, ... threads.
//
//   bench_engine --data state.data [--steps N] [--threads 1,2]      time a given state
//   bench_engine --alpha 2 --fc 0.5 --length 40 --width 40 --height 20 --tile 4x4
//                [--settle T] [--flow N] [-o DIR] ...                build one first
//   --phases: also print the seconds spent in each phase of the step (PHASES line)
//   mpirun -np P bench_engine --data state.data --threads 1   the same over P ranks
//
// The model is the paper's (contact defaults, dt 5e-5, 22 degrees) unless overridden; it
// must match the in.chute the state is run with in LAMMPS (bench/engine_vs_lammps.sh).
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
#include "core/digest.hpp"
#include "core/simulation.hpp"
#include "experiments/chute_pile.hpp"
#include "experiments/chute_setup.hpp"
#include "experiments/lammps_model.hpp"
#include "storage/lammps_data.hpp"
#include "storage/lammps_input.hpp"

using namespace chute;

namespace {

struct Options {
  std::string data;  // read the start from here; else build a pile
  std::uint64_t steps = 2000;
  std::vector<int> threads{1, 2};
  double angle_deg = 22.0;
  double dt = 5.0e-5;
  double k_n = core::ContactParams{}.k_n;
  // building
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
  std::string out_dir;        // write the start as state.data + in.chute here
  bool prepare_only = false;  // build and write, time nothing
  bool phases = false;        // also print seconds per phase (a clock read per phase)
};

[[noreturn]] void usage(const char* why) {
  std::fprintf(stderr,
               "bench_engine: %s\n"
               "usage: bench_engine (--data FILE | --alpha A --fc F --length L --width W "
               "--height H [--tile KXxKY] [--coverage C] [--settle T] [--flow N] [--seed S] "
               "[-o DIR] [--prepare-only])\n"
               "                    [--steps N] [--threads 1,2] [--angle DEG] [--dt DT] "
               "[--kn KN]\n",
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
    else if (a == "--steps")
      o.steps = std::stoull(value());
    else if (a == "--angle")
      o.angle_deg = std::stod(value());
    else if (a == "--dt")
      o.dt = std::stod(value());
    else if (a == "--kn")
      o.k_n = std::stod(value());
    else if (a == "--alpha")
      o.alpha = std::stod(value());
    else if (a == "--fc")
      o.fc = std::stod(value());
    else if (a == "--length")
      o.length = std::stod(value());
    else if (a == "--width")
      o.width = std::stod(value());
    else if (a == "--height")
      o.height = std::stod(value());
    else if (a == "--seed")
      o.seed = std::stoull(value());
    else if (a == "--settle")
      o.settle_time = std::stod(value());
    else if (a == "--coverage")
      o.coverage = std::stod(value());
    else if (a == "--tile") {
      const std::string t = value();
      const auto x = t.find('x');
      if (x == std::string::npos) usage("--tile takes KXxKY, e.g. 4x4");
      o.tile_x = std::stoi(t.substr(0, x));
      o.tile_y = std::stoi(t.substr(x + 1));
    } else if (a == "--flow")
      o.flow = std::stoull(value());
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

// The timed model, or (settling) the softer, faster-to-settle one.
core::SimulationParams params(const Options& o, bool tilted, bool settling = false) {
  core::SimulationParams p;
  p.contact.k_n = settling ? o.settle_k_n : o.k_n;
  if (settling) p.contact.restitution = o.settle_e;
  p.dt = settling ? o.settle_dt : o.dt;
  p.gravity = experiments::chute_gravity(tilted ? o.angle_deg : 0.0);
  p.wall_z = 0.0;
  return p;
}

// Copies of a settled tile side by side: the pile of a large box for the settling cost
// of a small one. Each copy's ids are offset by the tile's particle count; contact
// histories are dropped (a data file carries none either).
core::State tiled(const core::State& tile, int kx, int ky) {
  core::State out;
  out.box = {tile.box.lx * kx, tile.box.ly * ky};
  const core::Particles& p = tile.particles;
  const std::uint64_t n = p.size();
  out.particles.reserve(n * kx * ky);
  for (int ty = 0; ty < ky; ++ty)
    for (int tx = 0; tx < kx; ++tx)
      for (std::size_t k = 0; k < n; ++k) {
        const std::uint64_t copy = static_cast<std::uint64_t>(ty * kx + tx);
        const core::Vec3 x(p.position[k].x() + tx * tile.box.lx,
                           p.position[k].y() + ty * tile.box.ly, p.position[k].z());
        out.particles.add(copy * n + p.id[k], p.species[k], p.frozen[k] != 0, p.radius[k],
                          p.mass[k], x);
        out.particles.velocity.back() = p.velocity[k];
        out.particles.angular_velocity.back() = p.angular_velocity[k];
      }
  out.canonicalize();
  return out;
}

// A flowing chute of the options: one tile of the pile settled (the project's criterion,
// capped at settle_time), tiled to the full box, tilted and flowed for `flow` steps.
core::State build_start(const Options& o) {
  experiments::PileSpec spec;
  spec.alpha = o.alpha;
  spec.coarse_mass_fraction = o.fc;
  spec.length = o.length / o.tile_x;
  spec.width = o.width / o.tile_y;
  spec.resting_height = o.height;
  spec.base_coarse_coverage = o.coverage;
  spec.seed = o.seed;
  experiments::Pile pile = experiments::build_pile(spec);
  std::fprintf(stderr, "tile: %zu particles (%llu base, %llu fine, %llu coarse)\n",
               pile.state.particles.size(), static_cast<unsigned long long>(pile.base_count),
               static_cast<unsigned long long>(pile.blocks.fine),
               static_cast<unsigned long long>(pile.blocks.coarse));
  experiments::SettleSpec settling;
  settling.dt = o.settle_dt;
  settling.max_time = o.settle_time;
  core::Simulation tile(pile.state, params(o, false, true));
  tile.evaluate_forces();
  const auto r = experiments::settle(tile, settling, pile.blocks.fine + pile.blocks.coarse);
  std::fprintf(stderr, "tile settled after %llu steps, KE/particle %.3g\n",
               static_cast<unsigned long long>(r.steps), r.kinetic_energy_per_particle);
  // Stiffen the contacts to the timed k_n in ten steps of 10^(1/10), still dissipative, so
  // the soft overlaps relax instead of exploding: a sudden 10x stiffer pack boils (|v| ~
  // 0.4) and keeps only a few percent of its contacts.
  for (int stage = 1; stage <= 10; ++stage) {
    core::SimulationParams sp = params(o, false, true);
    sp.contact.k_n = o.settle_k_n * std::pow(o.k_n / o.settle_k_n, stage / 10.0);
    sp.dt = o.dt;
    tile.set_params(sp);
    tile.advance(1000);
  }
  const double mobile = static_cast<double>(pile.blocks.fine + pile.blocks.coarse);
  std::fprintf(stderr, "tile stiffened to k_n %g: KE/particle %.3g, %zu touching pairs\n", o.k_n,
               tile.kinetic_energy() / mobile, tile.stats().touching_pairs);
  core::Simulation sim(tiled(tile.state(), o.tile_x, o.tile_y), params(o, true));
  sim.evaluate_forces();
  sim.advance(o.flow);
  std::fprintf(stderr, "tiled %dx%d and flowed %llu steps: %zu particles, KE %.4g, %zu touching\n",
               o.tile_x, o.tile_y, static_cast<unsigned long long>(o.flow), sim.particles().size(),
               sim.kinetic_energy(), sim.stats().touching_pairs);
  return sim.state();
}

}  // namespace

int lead(int argc, char** argv) {
  try {
    const Options o = parse(argc, argv);
    core::State start = o.data.empty() ? build_start(o) : storage::read_lammps_data(o.data, {});
    if (!o.out_dir.empty()) {
      const std::filesystem::path dir(o.out_dir);
      std::filesystem::create_directories(dir);
      storage::write_lammps_data(dir / "state.data", start, "bench_engine start");
      const experiments::LammpsModel m = experiments::lammps_model(params(o, true), o.angle_deg);
      storage::LammpsInputOptions lo;
      lo.steps = o.steps;
      lo.thermo_every = o.steps;
      storage::write_lammps_input(dir / "in.chute", m, lo);
      // Time what LAMMPS will run: the file's state, contacts fresh.
      start = storage::read_lammps_data(dir / "state.data", {});
    }
    if (o.prepare_only) return 0;
    start.pair_history.clear();
    start.wall_history.clear();
    const std::size_t n = start.particles.size();
    std::optional<core::Digest> first;
    for (int t : o.threads) {
      omp_set_num_threads(t);
      core::Simulation sim(start, params(o, true));
      sim.evaluate_forces();  // as LAMMPS's setup, outside the timed loop as there
      sim.time_phases(o.phases);
      const auto t0 = std::chrono::steady_clock::now();
      const std::clock_t c0 = std::clock();
      sim.advance(o.steps);
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      // CPU share of the threads: well below 100% means other work took the cores.
      const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC / (s * t);
      const core::Digest d = core::state_digest(sim.state());
      const bool same = !first || *first == d;
      if (!first) first = d;
      const double rate = static_cast<double>(n) * static_cast<double>(o.steps) / s;
      std::printf(
          "RESULT ranks=%d threads=%d particles=%zu steps=%llu seconds=%.3f rate=%.4g cpu=%.0f%% "
          "neighbor_builds=%llu candidates=%zu touching=%zu digest=%s%s\n",
          sim.ranks(), t, n, static_cast<unsigned long long>(o.steps), s, rate, 100.0 * cpu,
          static_cast<unsigned long long>(sim.stats().neighbor_builds), sim.stats().candidate_pairs,
          sim.stats().touching_pairs, core::to_hex(d).substr(0, 16).c_str(),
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
