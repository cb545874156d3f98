// chute log RUN [--json]: the run's events, one line each, with its lineage; --json prints
// them as JSON Lines, one object per event (cli/run_json.hpp).
#include <cstdio>

#include "cli/run_json.hpp"
#include "cli/store_option.hpp"
#include "cli/verbs.hpp"
#include "storage/event_format.hpp"

namespace chute::cli {

namespace {

struct LogOptions {
  std::string run;
  std::optional<std::string> store;
  bool json = false;
};

int log(const LogOptions& o) {
  storage::RunStore store = open_store(o.store);
  const std::string id = store.resolve_run(o.run);
  const storage::LogContents contents = store.read_events(id);
  if (!contents.warning.empty()) std::fprintf(stderr, "%s\n", contents.warning.c_str());
  if (o.json) {
    for (const auto& e : contents.events) std::printf("%s\n", event_json(id, e).c_str());
    return 0;
  }
  std::printf("run %s\n", id.c_str());
  for (const auto& e : contents.events) std::printf("%s\n", storage::format_event(e).c_str());
  return 0;
}

}  // namespace

void register_log(CLI::App& app) {
  auto* cmd = app.add_subcommand("log", "Print a run's event log");
  auto o = std::make_shared<LogOptions>();
  cmd->add_option("run", o->run, "Run id or a unique prefix of at least 6 hex digits")->required();
  add_store_option(cmd, o->store);
  cmd->add_flag("--json", o->json, "JSON Lines: one object per event, each with the run id");
  cmd->callback([o] { set_exit_code(log(*o)); });
}

}  // namespace chute::cli
