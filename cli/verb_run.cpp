// chute run MANIFEST.toml: create the run in the store, build the pile and settle it (or
// take the [initial] LAMMPS data file), tilt, flow, checkpoint and record profiles; the
// last line printed is the final digest. --continue resumes the run instead if it exists
// (what a Slurm task runs, since a requeued task starts the same command again); --slurm
// submits the run to Slurm as a one-task batch (cli/verb_sweep_slurm.cpp).
#include <cstdio>
#include <string>

#include "cli/driver_progress.hpp"
#include "cli/option_checks.hpp"
#include "cli/slurm_cli.hpp"
#include "cli/stepping_options.hpp"
#include "cli/store_option.hpp"
#include "cli/verbs.hpp"
#include "provenance/manifest/canonical.hpp"
#include "provenance/manifest/manifest.hpp"
#include "provenance/run/lammps_start.hpp"
#include "provenance/run/run_driver.hpp"
#include "provenance/run/stop_request.hpp"

namespace chute::cli {

namespace {

struct RunOptions {
  std::string manifest;
  std::optional<std::string> store;
  int threads = 0;
  long long steps = -1;
  bool continue_existing = false;
  std::string expect_id;
  SlurmCliOptions slurm;
};

int submit(const RunOptions& o, const provenance::Manifest& m) {
  if (provenance::starts_from_lammps_data(m))
    throw std::invalid_argument(o.manifest +
                                ": initial.lammps_data: --slurm sends the manifest alone, not its "
                                "data file; run it here, or on the cluster with `chute run`");
  if (o.steps >= 0 || o.continue_existing || !o.expect_id.empty() || o.threads > 0)
    throw std::invalid_argument(
        "--slurm runs the whole duration with --cpus-per-task threads; "
        "--steps, --continue, --expect-id and --threads are for a run "
        "here");
  const storage::RunStore store = open_store(o.store);
  const std::string id = provenance::manifest_run_id(m);
  provenance::Batch batch = provenance::make_batch(
      store, "run",
      {{0, m.particles.alpha, m.particles.coarse_mass_fraction, id, provenance::describe(m)}});
  return submit_batch(store, batch, o.slurm.request);
}

int run(const RunOptions& o) {
  apply_threads(o.threads);
  const provenance::Manifest m = provenance::load_manifest(o.manifest);
  if (o.slurm.slurm) return submit(o, m);
  // A data-file start is read, checked and pinned before the store is opened.
  std::optional<provenance::PinnedStart> pinned;
  if (provenance::starts_from_lammps_data(m)) {
    pinned = provenance::pin_lammps_start(m, o.manifest);
    provenance::require_profiles_cover(*pinned, o.manifest);
  }
  const std::string id = provenance::manifest_run_id(pinned ? pinned->manifest : m);
  if (!o.expect_id.empty() && id != o.expect_id)
    throw std::runtime_error(o.manifest + " has run id " + id + " with this binary, not " +
                             o.expect_id +
                             " as expected: the code version differs from the one that wrote "
                             "the job (was chute rebuilt?); nothing was run");
  provenance::install_stop_handlers();
  storage::RunStore store = open_store(o.store);
  provenance::DriverOptions d = terminal_driver_options();
  apply_steps(o.steps, d);
  const auto r = o.continue_existing && store.has_created_run(id)
                     ? provenance::resume_run(store, id, d)
                 : pinned ? provenance::start_run(store, pinned->manifest, d, &pinned->bytes)
                          : provenance::start_run(store, m, d);
  print_run_result(store, r);
  return run_exit_code(r);
}

}  // namespace

void register_run(CLI::App& app) {
  auto* cmd = app.add_subcommand("run", "Create a run from a manifest and execute it");
  auto o = std::make_shared<RunOptions>();
  cmd->add_option("manifest", o->manifest, "Manifest (TOML)")->required();
  add_store_option(cmd, o->store);
  add_threads_option(cmd, o->threads);
  add_steps_option(cmd, o->steps);
  cmd->add_flag("--continue", o->continue_existing,
                "If the run exists, resume it (a finished one: nothing to do)");
  cmd->add_option("--expect-id", o->expect_id,
                  "Refuse to run unless the manifest's run id is this one");
  add_slurm_options(cmd, o->slurm);
  cmd->callback([o] { set_exit_code(run(*o)); });
}

}  // namespace chute::cli
