// chute ls [--json]: the runs in the store, each with its status, how far its flow has gone,
// the parameters that tell runs of a study apart (alpha, f_c, angle), whether the flow was
// steady over its averaging window (the summary's test) and its lineage. --json prints the
// same rows, with the results so far (segregation index, H, bursts), as one JSON array
// (cli/run_json.hpp; the schema is in the README).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>

#include "cli/json_text.hpp"
#include "cli/run_json.hpp"
#include "cli/store_option.hpp"
#include "cli/verbs.hpp"
#include "provenance/run/run_summary.hpp"

namespace chute::cli {

namespace {

// "yes" / "no" from a finished run's summary, "-" while there is none, "?" if its profiles
// cannot be read: one unreadable file does not hide the other runs.
std::string steady_column(const provenance::RunSummary& r) {
  if (r.state != "finished") return "-";
  return r.results_error.empty() ? r.results.steady : "?";
}

void print_text_row(const provenance::RunSummary& r) {
  if (r.state == "damaged") {
    std::printf("%-14s %-10s  %s\n", r.run_id.substr(0, 12).c_str(), "damaged", r.damage.c_str());
    return;
  }
  std::string lineage = "-";
  if (r.fork)
    lineage = "fork of " + r.fork->parent_run_id.substr(0, 12) + "@" +
              std::to_string(r.fork->parent_step);
  char flow[40] = "-";
  if (std::isfinite(r.flow_time))
    std::snprintf(flow, sizeof flow, "%.6g / %.6g", r.flow_time, r.duration);
  std::printf("%-14s %-10s %12llu %17s %6.3g %6.3g %6.3g %6s  %s\n", r.run_id.substr(0, 12).c_str(),
              r.state.c_str(), static_cast<unsigned long long>(r.last_step), flow, r.alpha,
              r.coarse_mass_fraction, r.angle_deg, steady_column(r).c_str(), lineage.c_str());
}

}  // namespace

void register_ls(CLI::App& app) {
  auto* cmd = app.add_subcommand("ls", "List the runs in the store");
  auto store_flag = std::make_shared<std::optional<std::string>>();
  auto json = std::make_shared<bool>(false);
  add_store_option(cmd, *store_flag);
  cmd->add_flag("--json", *json,
                "One JSON array of the runs, with their results so far (schema: README)");
  cmd->callback([store_flag, json] {
    storage::RunStore store = open_store(*store_flag);
    // A mistyped --store is an error, not an empty store.
    std::error_code ec;
    if (!std::filesystem::is_directory(store.root(), ec))
      throw std::invalid_argument("no store at " + store.root().string() +
                                  " (no such folder; check --store or $CHUTE_STORE)");
    int damaged = 0;
    if (!*json)
      std::printf("%-14s %-10s %12s %17s %6s %6s %6s %6s  %s\n", "run", "status", "step",
                  "flow time / end", "alpha", "f_c", "angle", "steady", "lineage");
    JsonArray array(",\n ");
    for (const auto& id : store.list_runs()) {
      const auto r = provenance::summarize_run(store, id,
                                               *json ? provenance::ReadResults::of_every_run
                                                     : provenance::ReadResults::of_finished_runs);
      damaged += r.state == "damaged";
      if (*json)
        array.add(run_summary_json(r));
      else
        print_text_row(r);
    }
    if (*json) std::printf("%s\n", array.str().c_str());
    if (damaged > 0)
      std::fprintf(stderr, "chute: error: %d damaged run%s in %s (listed as damaged)\n", damaged,
                   damaged == 1 ? "" : "s", store.root().string().c_str());
    set_exit_code(damaged > 0 ? 1 : 0);
  });
}

}  // namespace chute::cli
