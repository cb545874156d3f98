// chute bursts RUN: the kinetic-energy bursts of a run, from its end-of-run summary (or
// detected in the samples so far for an unfinished run); `chute replay RUN --burst K`
// slices around one.
#include <cstdio>
#include <string>

#include "cli/store_option.hpp"
#include "cli/verbs.hpp"
#include "provenance/replay.hpp"

namespace chute::cli {

void register_bursts(CLI::App& app) {
  auto* cmd = app.add_subcommand("bursts", "List the kinetic-energy bursts of a run");
  auto run = std::make_shared<std::string>();
  auto store_flag = std::make_shared<std::optional<std::string>>();
  cmd->add_option("run", *run, "Run id or a unique prefix of at least 6 hex digits")->required();
  add_store_option(cmd, *store_flag);
  cmd->callback([=] {
    storage::RunStore store = open_store(*store_flag);
    const std::string id = store.resolve_run(*run);
    const auto bursts = provenance::run_bursts(store, id);
    std::printf("run %s: %zu burst%s\n", id.c_str(), bursts.size(), bursts.size() == 1 ? "" : "s");
    if (!bursts.empty())
      std::printf("%3s %10s %10s %10s %12s %12s %8s %8s %8s\n", "K", "start", "peak", "end",
                  "peak KE", "baseline", "H start", "H end", "H max");
    for (std::size_t k = 0; k < bursts.size(); ++k) {
      const auto& b = bursts[k];
      std::printf("%3zu %10.4g %10.4g %10.4g %12.5g %12.5g %8.4g %8.4g %8.4g\n", k + 1,
                  b.start_time, b.peak_time, b.end_time, b.peak_energy, b.baseline_energy,
                  b.flow_height_start, b.flow_height_end, b.flow_height_max);
    }
    set_exit_code(0);
  });
}

}  // namespace chute::cli
