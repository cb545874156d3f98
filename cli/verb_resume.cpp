// chute resume RUN [--until T]: continue a run from its latest checkpoint.
#include <cstdio>

#include "cli/driver_progress.hpp"
#include "cli/option_checks.hpp"
#include "cli/stepping_options.hpp"
#include "cli/store_option.hpp"
#include "cli/verbs.hpp"
#include "provenance/run/run_driver.hpp"

namespace chute::cli {

namespace {

struct ResumeOptions {
  std::string run;
  std::optional<std::string> store;
  std::optional<double> until;
  int threads = 0;
};

int resume(const ResumeOptions& o) {
  apply_threads(o.threads);
  provenance::install_stop_handlers();
  storage::RunStore store = open_store(o.store);
  const std::string id = store.resolve_run(o.run);
  provenance::DriverOptions d = terminal_driver_options();
  d.until_flow_time = o.until;
  const auto r = provenance::resume_run(store, id, d);
  print_run_result(store, r);
  return run_exit_code(r);
}

}  // namespace

void register_resume(CLI::App& app) {
  auto* cmd = app.add_subcommand("resume", "Continue a run from its latest checkpoint");
  auto o = std::make_shared<ResumeOptions>();
  cmd->add_option("run", o->run, "Run id or a unique prefix of at least 6 hex digits")->required();
  add_store_option(cmd, o->store);
  cmd->add_option("--until", o->until, "Stop at this flow time (default: the run's duration)")
      ->check(finite_non_negative());
  add_threads_option(cmd, o->threads);
  cmd->callback([o] { set_exit_code(resume(*o)); });
}

}  // namespace chute::cli
