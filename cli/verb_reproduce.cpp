// chute reproduce RUN|BUNDLE [--until T]: re-execute a recorded run in a scratch store and
// compare every recorded digest as it passes (provenance/run/reproduce.hpp). Exit 0 when all
// agree, 1 at the first difference. --until verifies the first T time units of flow only:
// a reader can check the first hour of a day-long published run.
#include <cstdio>
#include <filesystem>
#include <string>

#include "cli/driver_progress.hpp"
#include "cli/option_checks.hpp"
#include "cli/stepping_options.hpp"
#include "cli/store_option.hpp"
#include "cli/verbs.hpp"
#include "provenance/manifest/keys.hpp"
#include "provenance/run/reproduce.hpp"

namespace chute::cli {

namespace {

struct ReproduceOptions {
  std::string source;
  std::optional<std::string> store;
  int threads = 0;
  std::optional<double> until;
};

int reproduce(const ReproduceOptions& o) {
  apply_threads(o.threads);
  const provenance::DriverOptions terminal = terminal_driver_options();
  provenance::ReproduceOptions options;
  options.progress = terminal.progress;
  options.notice = terminal.notice;
  options.until_flow_time = o.until;
  provenance::ReproduceReport r;
  // An existing file is a bundle, a folder a published record (events.log + manifest.toml);
  // anything else names a run in the store.
  std::error_code ec;
  if (std::filesystem::is_regular_file(o.source, ec)) {
    r = provenance::reproduce_bundle(o.source, options);
  } else if (std::filesystem::is_directory(o.source, ec)) {
    r = provenance::reproduce_record(o.source, options);
  } else {
    storage::RunStore store = open_store(o.store);
    r = provenance::reproduce_run(store, store.resolve_run(o.source), options);
  }
  if (r.code_difference) std::printf("note: %s; reproducing anyway\n", r.code_difference->c_str());
  for (auto step : r.conflicting_steps)
    std::printf("warning: the original recorded several digests at step %llu\n",
                static_cast<unsigned long long>(step));
  if (r.mismatch) {
    std::printf("run %s differs at step %llu\n  recorded   %s\n  reproduced %s\n", r.run_id.c_str(),
                static_cast<unsigned long long>(r.mismatch->step), r.mismatch->recorded.c_str(),
                r.mismatch->reproduced.c_str());
    std::printf("(identical at the %zu recorded step%s before it)\n", r.compared_steps - 1,
                r.compared_steps == 2 ? "" : "s");
    return 1;
  }
  if (r.profiles_mismatch) {
    std::printf(
        "run %s: identical digests, but its finished profiles.h5 differs\n"
        "  recorded   sha256 %s\n  reproduced sha256 %s\n",
        r.run_id.c_str(), r.profiles_mismatch->recorded.c_str(),
        r.profiles_mismatch->reproduced.c_str());
    return 1;
  }
  const std::size_t expected = r.recorded_until.value_or(r.recorded_steps);
  if (!r.identical()) {
    std::printf("run %s: compared %zu of %zu recorded steps; not reproduced\n", r.run_id.c_str(),
                r.compared_steps, expected);
    return 1;
  }
  if (r.recorded_until) {
    std::printf(
        "run %s identical at all %zu recorded steps up to flow time %s (step %llu); "
        "%zu later recorded steps not checked\n",
        r.run_id.c_str(), expected, provenance::format_float(*o.until).c_str(),
        static_cast<unsigned long long>(r.reached_step), r.recorded_steps - expected);
    return 0;
  }
  std::printf("run %s identical at all %zu recorded steps\n", r.run_id.c_str(), r.recorded_steps);
  return 0;
}

}  // namespace

void register_reproduce(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "reproduce", "Re-execute a run (or a bundle) in a scratch store and verify every digest");
  auto o = std::make_shared<ReproduceOptions>();
  cmd->add_option("source", o->source,
                  "Run id or unique prefix, a bundle file, or a published record's folder")
      ->required();
  add_store_option(cmd, o->store);
  add_threads_option(cmd, o->threads);
  cmd->add_option("--until", o->until,
                  "Verify only up to this flow time (time units after the tilt) and stop")
      ->check(finite_non_negative());
  cmd->callback([o] { set_exit_code(reproduce(*o)); });
}

}  // namespace chute::cli
