// chute ls: the runs in the store with their status and lineage.
#include <cstdio>

#include "cli/store_option.hpp"
#include "cli/verbs.hpp"

namespace chute::cli {

void register_ls(CLI::App& app) {
  auto* cmd = app.add_subcommand("ls", "List the runs in the store");
  auto store_flag = std::make_shared<std::optional<std::string>>();
  add_store_option(cmd, *store_flag);
  cmd->callback([store_flag] {
    storage::RunStore store = open_store(*store_flag);
    std::printf("%-14s %-10s %12s  %s\n", "run", "status", "step", "lineage");
    for (const auto& id : store.list_runs()) {
      const auto s = store.status(id);
      const char* state = s.finished ? "finished" : s.failure ? "failed" : "unfinished";
      std::string lineage = "-";
      if (s.fork)
        lineage = "fork of " + s.fork->parent_run_id.substr(0, 12) + "@" +
                  std::to_string(s.fork->parent_step);
      std::printf("%-14s %-10s %12llu  %s\n", id.substr(0, 12).c_str(), state,
                  static_cast<unsigned long long>(s.last_step), lineage.c_str());
    }
    set_exit_code(0);
  });
}

}  // namespace chute::cli
