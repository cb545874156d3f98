// chute export-lammps (MANIFEST.toml | RUN[@STEP]) [--steps N] -o DIR: a chute as LAMMPS
// files. From a manifest it builds the pile, settles and tilts it as `chute run` does (or
// starts from the manifest's [initial] lammps_data); from a stored run it takes the
// checkpoint at STEP (default: the latest) and the run's recorded model. It runs N flowing
// steps, then writes DIR/state.data (positions, image flags, velocities, spins at %.17g;
// types 1 fine, 2 coarse, 3 fine base, 4 coarse base) and DIR/in.chute, an input for
// Debian's LAMMPS with the same model.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>

#include "cli/option_checks.hpp"
#include "cli/output_path.hpp"
#include "cli/progress.hpp"
#include "cli/run_checkpoint.hpp"
#include "cli/stepping_options.hpp"
#include "cli/store_option.hpp"
#include "cli/verbs.hpp"
#include "core/simulation.hpp"
#include "experiments/lammps_model.hpp"
#include "provenance/run/lammps_start.hpp"
#include "provenance/manifest/manifest.hpp"
#include "provenance/manifest/manifest_adapters.hpp"
#include "provenance/run/run_driver.hpp"
#include "experiments/stepping.hpp"
#include "provenance/run/start_sources.hpp"
#include "storage/lammps_data.hpp"
#include "storage/lammps_input.hpp"

namespace chute::cli {

namespace {

struct ExportOptions {
  std::string source;  // a manifest file, or RUN[@STEP] of the store
  std::optional<std::string> store;
  std::string out_dir;
  long long steps = 0;
  int threads = 0;
  long long lammps_steps = 1000;
  long long dump_every = 0;
};

// The manifest's starting state, settled: the built pile after the settling stage, or the
// data file of [initial] as it is (a data file is taken as an already settled start); the
// start `chute run` records for the same manifest (provenance/run/start_sources.hpp).
core::Simulation settled_start(const provenance::Manifest& m, const std::string& manifest_path) {
  if (provenance::starts_from_lammps_data(m)) {
    const provenance::PinnedStart pinned = provenance::pin_lammps_start(m, manifest_path);
    std::fprintf(stderr, "start: %zu particles from %s (sha256 %s), settling skipped\n",
                 pinned.state.particles.size(), m.initial.lammps_data.c_str(),
                 pinned.manifest.initial.lammps_data_sha256.c_str());
    return provenance::data_file_start(pinned.state, m);
  }
  std::optional<Progress> bar;
  provenance::StartCallbacks callbacks;
  callbacks.notice = [&](const std::string& text) {
    std::fprintf(stderr, bar ? "\n%s\n" : "%s\n", text.c_str());  // ends the progress line
    bar.reset();
  };
  callbacks.settling = [&](const core::Simulation& sim, std::uint64_t step, std::uint64_t max_steps,
                           double ke) {
    if (!bar) bar.emplace("settling", max_steps, sim.particles().size());
    char buf[64];
    std::snprintf(buf, sizeof buf, "KE/particle %.3g", ke);
    bar->update(step, buf);
  };
  return provenance::settled_pile(m, callbacks);
}

int export_lammps(const ExportOptions& o) {
  refuse_output_inside_store(o.out_dir, o.store);
  apply_threads(o.threads);
  if (o.steps < 0 || o.lammps_steps < 0 || o.dump_every < 0)
    throw std::invalid_argument("export-lammps: step counts must be >= 0");
  std::error_code ec;
  const bool from_manifest = std::filesystem::is_regular_file(o.source, ec);
  if (!from_manifest && (o.source.ends_with(".toml") || o.source.find('/') != std::string::npos))
    throw std::invalid_argument("export-lammps: " + o.source +
                                ": no such manifest file (or give RUN[@STEP] of the store)");
  std::optional<RunCheckpoint> stored;
  if (!from_manifest) stored = read_run_checkpoint(open_store(o.store), o.source);
  const provenance::Manifest m =
      from_manifest ? provenance::load_manifest(o.source)
                    : provenance::recorded_manifest(open_store(o.store).status(stored->run_id));
  core::Simulation sim =
      from_manifest
          ? settled_start(m, o.source)
          : core::Simulation(stored->state, provenance::simulation_params(m, /*tilted=*/true));

  const auto flow = static_cast<std::uint64_t>(o.steps);
  Progress bar("flowing", flow, sim.particles().size());
  const std::uint64_t first = sim.step_count();
  experiments::SteppingPlan plan;
  plan.end = first + flow;
  plan.at_step = [&](std::uint64_t, std::uint64_t now) { bar.update(now - first, ""); };
  experiments::step_through(sim, plan);
  if (flow > 0) bar.finish("");

  const std::filesystem::path dir(o.out_dir);
  std::filesystem::create_directories(dir);
  const core::State state = sim.state();
  char title[256];
  std::snprintf(title, sizeof title,
                "Chute state from %s at step %llu (export-lammps); ids = Chute id + 1",
                from_manifest ? std::filesystem::path(o.source).filename().string().c_str()
                              : ("run " + stored->run_id).c_str(),
                static_cast<unsigned long long>(state.step));
  storage::write_lammps_data(dir / "state.data", state, title);

  const core::SimulationParams sp = provenance::simulation_params(m, /*tilted=*/true);
  const experiments::LammpsModel model = experiments::lammps_model(sp, m.run.angle_deg);
  storage::LammpsInputOptions lo;
  lo.steps = static_cast<std::uint64_t>(o.lammps_steps);
  lo.skin = sp.skin;
  lo.dump_every = static_cast<std::uint64_t>(o.dump_every);
  storage::write_lammps_input(dir / "in.chute", model, lo);
  std::printf("wrote %s and %s (%zu particles, step %llu)\n", (dir / "state.data").c_str(),
              (dir / "in.chute").c_str(), state.particles.size(),
              static_cast<unsigned long long>(state.step));
  return 0;
}

}  // namespace

void register_export_lammps(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "export-lammps",
      "Write a manifest's settled chute, or a stored run's checkpoint, as state.data + in.chute");
  auto o = std::make_shared<ExportOptions>();
  cmd->add_option("source", o->source,
                  "Manifest (TOML), or RUN[@STEP] of the store (default step: the latest)")
      ->required();
  add_store_option(cmd, o->store);
  cmd->add_option("-o,--output", o->out_dir, "Folder for state.data and in.chute")->required();
  cmd->add_option("--steps", o->steps, "Flowing steps after the tilt, before writing (default 0)")
      ->check(whole_number_at_least(0));
  add_threads_option(cmd, o->threads);
  cmd->add_option("--lammps-steps", o->lammps_steps,
                  "`run` length written into in.chute (default 1000; lmp -var steps N overrides)")
      ->check(whole_number_at_least(0));
  cmd->add_option("--dump-every", o->dump_every,
                  "in.chute dumps x, v, omega, f, torque every N steps (default 0: no dump)")
      ->check(whole_number_at_least(0));
  cmd->callback([o] { set_exit_code(export_lammps(*o)); });
}

}  // namespace chute::cli
