// chute run MANIFEST.toml: create the run in the store, build the pile and settle it (or
// take the [initial] LAMMPS data file), tilt, flow, checkpoint and record profiles; the
// last line printed is the final digest.
#include <omp.h>

#include <cstdio>
#include <string>

#include "cli/driver_progress.hpp"
#include "cli/store_option.hpp"
#include "cli/verbs.hpp"
#include "provenance/lammps_start.hpp"
#include "provenance/manifest.hpp"
#include "provenance/run_driver.hpp"
#include "provenance/stop_request.hpp"

namespace chute::cli {

namespace {

struct RunOptions {
  std::string manifest;
  std::optional<std::string> store;
  int threads = 0;
  long long steps = -1;
};

int run(const RunOptions& o) {
  if (o.threads > 0) omp_set_num_threads(o.threads);
  const provenance::Manifest m = provenance::load_manifest(o.manifest);
  // A data-file start is read, checked and pinned before the store is opened.
  std::optional<provenance::PinnedStart> pinned;
  if (provenance::starts_from_lammps_data(m)) {
    pinned = provenance::pin_lammps_start(m, o.manifest);
    provenance::require_profiles_cover(*pinned, o.manifest);
  }
  provenance::install_stop_handlers();
  storage::RunStore store = open_store(o.store);
  provenance::DriverOptions d = terminal_driver_options();
  if (o.steps >= 0) d.max_flow_steps = static_cast<std::uint64_t>(o.steps);
  const auto r = pinned ? provenance::start_run(store, pinned->manifest, d, &pinned->bytes)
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
  cmd->add_option("--threads", o->threads, "OpenMP threads (results do not depend on it)");
  cmd->add_option("--steps", o->steps,
                  "Stop after this many flowing steps (resumable; default: the whole duration)");
  cmd->callback([o] { set_exit_code(run(*o)); });
}

}  // namespace chute::cli
