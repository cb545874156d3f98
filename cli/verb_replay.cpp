// chute replay RUN --from T1 --to T2 [--every DT] [--snapshots], or --burst K: re-simulate a
// window of a run with finer sampling into runs/<id>/slices/<from>-<to>.h5, verifying the
// recorded digests it passes (provenance/run/replay.hpp).
#include <cstdio>
#include <string>

#include "cli/driver_progress.hpp"
#include "cli/option_checks.hpp"
#include "cli/stepping_options.hpp"
#include "cli/store_option.hpp"
#include "cli/verbs.hpp"
#include "provenance/manifest/keys.hpp"
#include "provenance/run/replay.hpp"

namespace chute::cli {

namespace {

struct ReplayOptions {
  std::string run;
  std::optional<double> from, to, every, margin;
  std::optional<std::size_t> burst;
  bool snapshots = false;
  int threads = 0;
  std::optional<std::string> store;
};

int replay(const ReplayOptions& o) {
  apply_threads(o.threads);
  storage::RunStore store = open_store(o.store);
  provenance::ReplayRequest request;
  request.run_id = store.resolve_run(o.run);
  request.every = o.every;
  request.snapshots = o.snapshots;
  if (o.burst) {
    if (o.from || o.to) throw std::invalid_argument("give either --burst or --from/--to, not both");
    const auto bursts = provenance::run_bursts(store, request.run_id);
    if (*o.burst < 1 || *o.burst > bursts.size())
      throw std::invalid_argument("--burst " + std::to_string(*o.burst) + ": run " +
                                  request.run_id.substr(0, 12) + " has " +
                                  std::to_string(bursts.size()) + " burst" +
                                  (bursts.size() == 1 ? "" : "s") + " (see chute bursts)");
    std::tie(request.from_time, request.to_time) =
        provenance::burst_window(bursts[*o.burst - 1], o.margin);
  } else {
    if (!o.from || !o.to)
      throw std::invalid_argument("give --from and --to (flow times), or --burst K");
    request.from_time = *o.from;
    request.to_time = *o.to;
  }
  const provenance::DriverOptions terminal = terminal_driver_options();
  const auto r = provenance::replay_window(store, request, {terminal.progress, terminal.notice});
  const std::string path = (store.run_directory(request.run_id) / r.file).string();
  if (r.already_recorded) {
    std::printf("slice %s is already recorded (steps %llu to %llu)\n", path.c_str(),
                static_cast<unsigned long long>(r.from_step),
                static_cast<unsigned long long>(r.to_step));
    return 0;
  }
  std::printf(
      "replayed steps %llu to %llu from the checkpoint at step %llu: %zu recorded "
      "digest%s verified\n",
      static_cast<unsigned long long>(r.from_step), static_cast<unsigned long long>(r.to_step),
      static_cast<unsigned long long>(r.start_checkpoint_step), r.verified_digests,
      r.verified_digests == 1 ? "" : "s");
  std::printf("slice %s: %zu profile and kinetic-energy samples every %llu steps", path.c_str(),
              r.profile_samples, static_cast<unsigned long long>(r.every_steps));
  if (r.snapshots) std::printf(", %zu snapshots", r.snapshots);
  std::printf("\n");
  return 0;
}

}  // namespace

void register_replay(CLI::App& app) {
  auto* cmd = app.add_subcommand("replay", "Re-simulate a window of a run with finer output");
  auto o = std::make_shared<ReplayOptions>();
  cmd->add_option("run", o->run, "Run id or a unique prefix of at least 6 hex digits")->required();
  cmd->add_option("--from", o->from, "Window start (flow time)")->check(finite_non_negative());
  cmd->add_option("--to", o->to, "Window end (flow time)")->check(finite_non_negative());
  cmd->add_option("--burst", o->burst, "Replay around burst K (1-based, as chute bursts lists)")
      ->check(whole_number_at_least(1));
  cmd->add_option("--margin", o->margin,
                  "With --burst: time added on both sides (default: half the burst, at least 1)")
      ->check(finite_non_negative());
  cmd->add_option("--every", o->every,
                  "Sample interval (default: about a tenth of the run's kinetic-energy interval, "
                  "dividing it)")
      ->check(finite_non_negative());
  cmd->add_flag("--snapshots", o->snapshots, "Write an OVITO snapshot at every sample");
  add_threads_option(cmd, o->threads);
  add_store_option(cmd, o->store);
  cmd->callback([o] { set_exit_code(replay(*o)); });
}

}  // namespace chute::cli
