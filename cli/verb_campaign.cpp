// chute campaign run|status|report NAME: a study's grid of runs defined in
// experiments/campaigns/NAME.toml (provenance/batch/campaign.hpp).
//
//   run     imports the points carried in the repository, runs (or resumes) every point not
//           finished, at most --jobs at once, until done or --hours of wall time have gone
//           (then each run writes a checkpoint and stops), and publishes what it has: the
//           finished points' manifests and bundles, the unfinished points' latest checkpoints
//           as carried bundles. Repeating it continues; a finished campaign does nothing.
//   status  one line per point: state, flow time reached, segregation index so far (--json:
//           one JSON array of the points; with --budget an object of the points' costs).
//   report  summary.csv and the figures in the results folder, from the store.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "cli/json_text.hpp"
#include "cli/local_sweep.hpp"
#include "cli/mean_text.hpp"
#include "cli/option_checks.hpp"
#include "cli/python_script.hpp"
#include "cli/run_json.hpp"
#include "cli/store_option.hpp"
#include "cli/verbs.hpp"
#include "provenance/batch/campaign.hpp"
#include "provenance/manifest/keys.hpp"
#include "provenance/run/stop_request.hpp"
#include "storage/atomic_file.hpp"

namespace chute::cli {

namespace {

struct CampaignOptions {
  std::string name;
  std::optional<std::string> store;
  std::size_t jobs = 1;
  int threads = 0;
  double hours = 0.0;  // 0: no limit
  double progress_every = 60.0;
  bool budget = false;
  bool json = false;
  double rate = 8.0e6;
};

std::string num(double v, const char* format = "%.3g") {
  if (!std::isfinite(v)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

void print_rows(const std::vector<provenance::CampaignRow>& rows) {
  std::printf("%-18s %-12s %-11s %16s %9s %18s %7s %6s %6s %8s %7s\n", "point", "run", "state",
              "flow time / end", "S (last)", "S (mean +- se)", "H", "steady", "bursts", "steps/s",
              "left");
  bool raw = false;
  for (const auto& r : rows) {
    const std::string flow = num(r.flow_time, "%.4g") + " / " + num(r.duration, "%.4g");
    const std::string mark = r.normalizable ? "" : "*";
    const std::string left = std::isfinite(r.hours_left) ? num(r.hours_left, "%.1f") + " h" : "-";
    raw = raw || !r.normalizable;
    std::printf(
        "%-18s %-12s %-11s %16s %9s %18s %7s %6s %6zu %8s %7s\n", r.label.c_str(),
        r.run_id.substr(0, 12).c_str(), r.state.c_str(), flow.c_str(),
        (num(r.judged_index_final()) + mark).c_str(),
        (mean_with_error(r.judged_index_window_mean(), r.judged_index_window_error()) + mark)
            .c_str(),
        num(r.flow_height).c_str(), r.steady.c_str(), r.bursts,
        num(r.steps_per_second, "%.0f").c_str(), left.c_str());
  }
  if (std::any_of(rows.begin(), rows.end(),
                  [](const auto& r) { return std::isfinite(r.hours_left); }))
    std::printf(
        "steps/s: the median pace of a running point's last 5 logged segments; left: its steps "
        "left at that pace\n");
  if (raw)
    std::printf(
        "* the raw index 2 (COM_c - COM_f) / H: a start other than the stacked one has "
        "no +1 to normalize by\n");
}

provenance::Campaign load(const CampaignOptions& o) {
  return provenance::load_campaign(provenance::find_campaign(o.name));
}

int run(const CampaignOptions& o) {
  provenance::Campaign c = load(o);
  storage::RunStore store = open_store(o.store);
  provenance::install_stop_handlers();
  for (const auto& label : provenance::import_carried(store, c))
    std::fprintf(stderr, "imported the carried checkpoint of point %s\n", label.c_str());

  const std::vector<provenance::SweepPoint> points = provenance::execution_order(c);
  provenance::SweepOptions options = local_sweep_options(o.jobs, o.threads);
  options.progress_every = o.progress_every;
  const auto start = std::chrono::steady_clock::now();
  bool budget_spent = false;
  options.stop = [&] {
    if (provenance::stop_signal() != 0) return true;
    if (o.hours <= 0.0) return false;
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (elapsed < o.hours * 3600.0) return false;
    if (!budget_spent)
      std::fprintf(stderr, "wall-time budget of %s h spent: stopping the runs at a checkpoint\n",
                   provenance::format_float(o.hours).c_str());
    budget_spent = true;
    return true;
  };
  std::fprintf(stderr,
               "campaign %s: %zu of %zu points to run (the others are published), %zu at "
               "once, %d thread%s each\n",
               c.name.c_str(), points.size(), c.points.size(), o.jobs, options.threads,
               options.threads == 1 ? "" : "s");
  const auto sweep_rows = provenance::run_sweep(store, points, options);
  for (const auto& change : provenance::publish_points(store, c))
    std::fprintf(stderr, "%s\n", change.c_str());
  const auto rows = provenance::campaign_rows(store, c);
  print_rows(rows);
  int failed = 0, open = 0;
  for (const auto& r : sweep_rows) {
    failed += r.outcome == provenance::PointOutcome::failed;
    if (!r.log_tail.empty())
      std::fprintf(stderr, "run %s failed; the end of its output:\n%s",
                   r.run_id.substr(0, 12).c_str(), r.log_tail.c_str());
  }
  for (const auto& r : rows) open += r.state != "finished";
  if (open > 0)
    std::printf("%d of %zu points unfinished: `chute campaign run %s` continues them\n", open,
                rows.size(), o.name.c_str());
  else
    std::printf("campaign %s finished: `chute campaign report %s` writes its tables and figures\n",
                c.name.c_str(), o.name.c_str());
  if (failed > 0) return 1;
  return provenance::stop_signal() != 0 ? 128 + provenance::stop_signal() : 0;
}

// The budget: particle-steps per point (mobile particles x the steps of settling at most
// and flow) and the core-hours they take at `rate` particle-steps per second per core.
void print_budget(const provenance::Campaign& c, double rate) {
  double total = 0.0;
  std::printf("%-18s %9s %7s %10s %14s %11s\n", "point", "particles", "coarse", "steps",
              "particle-steps", "core-hours");
  for (const auto& p : c.points) {
    total += p.particle_steps();
    std::printf("%-18s %9llu %7llu %10llu %14.3g %11.2f\n", p.label.c_str(),
                static_cast<unsigned long long>(p.mobile_particles),
                static_cast<unsigned long long>(p.coarse_particles),
                static_cast<unsigned long long>(p.steps), p.particle_steps(),
                p.particle_steps() / rate / 3600.0);
  }
  std::printf("%-18s %9s %7s %10s %14.3g %11.2f  (at %.3g particle-steps/s per core)\n", "total",
              "", "", "", total, total / rate / 3600.0, rate);
}

std::string budget_json(const provenance::Campaign& c, double rate) {
  double total = 0.0;
  JsonArray points;
  for (const auto& p : c.points) {
    total += p.particle_steps();
    points.add(JsonObject()
                   .text("point", p.label)
                   .count("particles", p.mobile_particles)
                   .count("coarse", p.coarse_particles)
                   .count("steps", p.steps)
                   .number("particle_steps", p.particle_steps())
                   .number("core_hours", p.particle_steps() / rate / 3600.0)
                   .str());
  }
  return JsonObject()
      .text("campaign", c.name)
      .number("rate_particle_steps_per_s", rate)
      .raw("points", points.str())
      .number("total_particle_steps", total)
      .number("total_core_hours", total / rate / 3600.0)
      .str();
}

int status(const CampaignOptions& o) {
  provenance::Campaign c = load(o);
  if (o.budget) {
    if (o.json)
      std::printf("%s\n", budget_json(c, o.rate).c_str());
    else
      print_budget(c, o.rate);
    return 0;
  }
  const storage::RunStore store = open_store(o.store);
  provenance::bind_recorded_runs(store, c);
  const auto rows = provenance::campaign_rows(store, c);
  if (!o.json) {
    print_rows(rows);
    return 0;
  }
  std::printf("%s\n", json_array(rows, campaign_row_json).c_str());
  return 0;
}

int report(const CampaignOptions& o) {
  provenance::Campaign c = load(o);
  const storage::RunStore store = open_store(o.store);
  provenance::bind_recorded_runs(store, c);
  for (const auto& change : provenance::publish_points(store, c))
    std::fprintf(stderr, "%s\n", change.c_str());
  const auto rows = provenance::campaign_rows(store, c);
  print_rows(rows);
  std::filesystem::create_directories(c.results);
  const auto csv = c.results / "summary.csv";
  {
    const std::string text = provenance::summary_csv(rows);
    storage::TempFile temp(c.results);
    storage::write_all(temp.fd(), text.data(), text.size(), temp.path());
    temp.commit(csv, 0644);
  }
  std::printf("wrote %s\n", csv.string().c_str());
  std::printf("f_c* (the index crosses zero: coarse sink below it, rise above it):\n");
  for (const auto& f : provenance::fc_star(rows)) {
    const std::string v = std::isfinite(f.value) ? num(f.value, "%.2f")
                          : f.below_grid
                              ? "below " + num(f.lowest) + " (every point from there to " +
                                    num(f.highest) + " is usual)"
                          : f.above_grid ? "above " + num(f.highest) + " (every point from " +
                                               num(f.lowest) + " to there is reverse)"
                                         : "-";
    std::printf("  alpha %-4s %s  (%zu point%s with an index)\n",
                provenance::format_float(f.alpha).c_str(), v.c_str(), f.points,
                f.points == 1 ? "" : "s");
  }
  std::vector<std::string> args = {"-o", c.results.string()};
  for (const auto& r : rows)
    if (!r.profiles.empty() && std::filesystem::is_regular_file(r.profiles))
      args.push_back(provenance::format_float(r.alpha) + ":" +
                     provenance::format_float(r.coarse_mass_fraction) + ":" + r.state + ":" +
                     r.profiles.string());
  std::fflush(stdout);
  return run_python_script("chute campaign report", "chute_campaign_plot.py", args) == 0 ? 0 : 1;
}

}  // namespace

void register_campaign(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "campaign",
      "Run, follow and report a study's grid of runs (experiments/campaigns/NAME.toml)");
  cmd->require_subcommand(1);
  auto o = std::make_shared<CampaignOptions>();
  auto add_common = [&](CLI::App* sub) {
    sub->add_option("name", o->name,
                    "Campaign: NAME for experiments/campaigns/NAME.toml, or the file's path")
        ->required();
    add_store_option(sub, o->store);
  };
  auto* run_cmd =
      cmd->add_subcommand("run", "Run or continue every unfinished point, then publish them");
  add_common(run_cmd);
  run_cmd->add_option("--jobs", o->jobs, "Runs at once (default 1)")
      ->check(whole_number_at_least(1));
  run_cmd
      ->add_option("--threads", o->threads,
                   "OpenMP threads per run (default: the cores divided by --jobs)")
      ->check(thread_count());
  run_cmd
      ->add_option("--hours", o->hours,
                   "Wall-time budget: then every run checkpoints and stops (default: none)")
      ->check(finite_non_negative());
  run_cmd
      ->add_option("--progress-every", o->progress_every,
                   "Seconds between progress lines of the running points (default 60)")
      ->check(finite_non_negative());
  run_cmd->callback([o] { set_exit_code(run(*o)); });
  auto* status_cmd = cmd->add_subcommand("status", "One line per point: state and progress");
  add_common(status_cmd);
  status_cmd->add_flag("--budget", o->budget,
                       "The cost of every point before it runs: particles, steps, core-hours");
  status_cmd
      ->add_option("--rate", o->rate,
                   "Particle-steps per second per core for --budget (default 8e6, "
                   "measured for an alpha = 8 pile on this project's machines)")
      ->check(CLI::PositiveNumber);
  status_cmd->add_flag("--json", o->json,
                       "One JSON array of the points (with --budget: an object of their costs)");
  status_cmd->callback([o] { set_exit_code(status(*o)); });
  auto* report_cmd = cmd->add_subcommand(
      "report", "Publish finished points, write summary.csv and the figures to the results folder");
  add_common(report_cmd);
  report_cmd->callback([o] { set_exit_code(report(*o)); });
}

}  // namespace chute::cli
