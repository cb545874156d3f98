// chute ls: the runs in the store, each with its status, how far its flow has gone, the
// parameters that tell runs of a study apart (alpha, f_c, angle), whether the flow was
// steady over its averaging window (the summary's test) and its lineage.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>

#include "cli/store_option.hpp"
#include "cli/verbs.hpp"
#include "provenance/run_check.hpp"
#include "provenance/run_driver.hpp"
#include "storage/flow_start.hpp"
#include "storage/profiles_integrity.hpp"

namespace chute::cli {

namespace {

// "yes" / "no" from a finished run's summary (experiments/observables_steady.hpp), "-" while
// there is none, "?" if its profiles cannot be read: one unreadable file does not hide the
// other runs.
std::string steady_column(const storage::RunStore& store, const storage::RunStatus& s) {
  if (!s.finished) return "-";
  try {
    storage::ReadOptions series_only;
    series_only.profiles_from_step = std::numeric_limits<std::uint64_t>::max();
    const auto data = storage::read_verified_profiles(store, s.run_id, series_only);
    if (!data.summary || !std::isfinite(data.summary->steady.kinetic_energy_tolerance)) return "-";
    return data.summary->steady.steady ? "yes" : "no";
  } catch (const std::exception&) {
    return "?";
  }
}

}  // namespace

void register_ls(CLI::App& app) {
  auto* cmd = app.add_subcommand("ls", "List the runs in the store");
  auto store_flag = std::make_shared<std::optional<std::string>>();
  add_store_option(cmd, *store_flag);
  cmd->callback([store_flag] {
    storage::RunStore store = open_store(*store_flag);
    // A mistyped --store is an error, not an empty store.
    std::error_code ec;
    if (!std::filesystem::is_directory(store.root(), ec))
      throw std::invalid_argument("no store at " + store.root().string() +
                                  " (no such folder; check --store or $CHUTE_STORE)");
    int damaged = 0;
    std::printf("%-14s %-10s %12s %17s %6s %6s %6s %6s  %s\n", "run", "status", "step",
                "flow time / end", "alpha", "f_c", "angle", "steady", "lineage");
    for (const auto& id : store.list_runs()) {
      // One damaged run is listed as such; the others are still shown.
      if (const auto damage = provenance::run_damage(store, id)) {
        std::printf("%-14s %-10s  %s\n", id.substr(0, 12).c_str(), "damaged", damage->c_str());
        ++damaged;
        continue;
      }
      const auto s = store.status(id);
      const char* state = s.finished  ? "finished"
                          : s.failure ? "failed"
                          : s.stop    ? "stopped"
                                      : "unfinished";
      std::string lineage = "-";
      if (s.fork)
        lineage = "fork of " + s.fork->parent_run_id.substr(0, 12) + "@" +
                  std::to_string(s.fork->parent_step);
      const provenance::Manifest m = provenance::recorded_manifest(s);
      char flow[40] = "-";
      if (const auto start = storage::recorded_flow_start(store, s); start && s.last_step >= *start)
        std::snprintf(flow, sizeof flow, "%.6g / %.6g",
                      static_cast<double>(s.last_step - *start) * m.run.dt, m.run.duration);
      std::printf("%-14s %-10s %12llu %17s %6.3g %6.3g %6.3g %6s  %s\n", id.substr(0, 12).c_str(),
                  state, static_cast<unsigned long long>(s.last_step), flow, m.particles.alpha,
                  m.particles.coarse_mass_fraction, m.run.angle_deg,
                  steady_column(store, s).c_str(), lineage.c_str());
    }
    if (damaged > 0)
      std::fprintf(stderr, "chute: error: %d damaged run%s in %s (listed as damaged)\n", damaged,
                   damaged == 1 ? "" : "s", store.root().string().c_str());
    set_exit_code(damaged > 0 ? 1 : 0);
  });
}

}  // namespace chute::cli
