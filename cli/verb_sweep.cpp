// chute sweep MANIFEST.toml --alpha 2,4 --fc 0.3:0.5:0.1 [--jobs N]: one run per (alpha,
// f_c) point, at most N `chute run` children at once; finished points are skipped and
// unfinished ones resumed (provenance/batch/sweep.hpp). Ends with a table of the points and a
// figure of their segregation index (chute_sweep_plot.py), whose path it prints.
//
// With --slurm the points go to Slurm as one job array instead (cli/verb_sweep_slurm.cpp);
// --status shows what became of them and --gather draws the table and figure once they
// are done, as the local sweep does.
#include <cstdio>
#include <filesystem>
#include <string>

#include "cli/local_sweep.hpp"
#include "cli/option_checks.hpp"
#include "cli/output_path.hpp"
#include "cli/python_script.hpp"
#include "cli/slurm_cli.hpp"
#include "cli/store_option.hpp"
#include "cli/verbs.hpp"
#include "core/sha256.hpp"
#include "provenance/manifest/keys.hpp"
#include "provenance/manifest/manifest.hpp"
#include "provenance/batch/sweep.hpp"

namespace chute::cli {

namespace {

struct SweepOptions {
  std::string manifest;
  std::string alpha;
  std::string fc;
  std::size_t jobs = 1;
  int threads = 0;
  std::optional<std::string> store;
  std::string plot;  // "": <store>/plots/sweep-<points>.png
  bool no_plot = false;
  SlurmCliOptions slurm;
  bool status = false;
  bool json = false;
  bool gather = false;
};

// The default figure's name: one per set of points, so two sweeps never overwrite each
// other's figure and a repeated sweep replaces its own.
std::string default_plot(const storage::RunStore& store,
                         const std::vector<provenance::SweepRow>& rows) {
  std::string ids;
  for (const auto& r : rows) ids += r.run_id + "\n";
  return (store.root() / "plots" / ("sweep-" + core::sha256_hex(ids).substr(0, 12) + ".png"))
      .string();
}

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

std::vector<provenance::SweepPoint> planned_points(const SweepOptions& o) {
  if (o.manifest.empty() || o.alpha.empty() || o.fc.empty())
    throw std::invalid_argument("chute sweep needs a manifest, --alpha and --fc" +
                                std::string(o.gather ? " (--gather finds the sweep by them)" : ""));
  const auto alphas = provenance::parse_sweep_values(o.alpha, "--alpha");
  const auto fcs = provenance::parse_sweep_values(o.fc, "--fc");
  return provenance::plan_sweep(o.manifest, alphas, fcs);
}

// The table and the figure of a sweep's rows; returns how many points are not finished
// (plus one if the figure failed).
int report(const storage::RunStore& store, const std::vector<provenance::SweepRow>& rows,
           const SweepOptions& o) {
  std::printf("%8s %8s  %-12s %10s %8s  %s\n", "alpha", "f_c", "run", "S (final)", "H", "status");
  int failures = 0;
  for (const auto& r : rows) {
    std::string status = provenance::outcome_name(r.outcome);
    if (o.gather)
      status = r.finished ? "finished" : store.has_run(r.run_id) ? "unfinished" : "not run";
    else if (r.outcome == provenance::PointOutcome::failed)
      status += " (exit " + std::to_string(r.exit_code) + ")";
    else if (!r.finished)
      status += ", unfinished";
    std::printf("%8s %8s  %-12s %10s %8s  %s\n", provenance::format_float(r.alpha).c_str(),
                provenance::format_float(r.coarse_mass_fraction).c_str(),
                r.run_id.substr(0, 12).c_str(), num(r.segregation_final).c_str(),
                num(r.flow_height).c_str(), status.c_str());
    if (!r.finished) ++failures;
  }
  if (!o.no_plot) {
    std::vector<std::string> args;
    for (const auto& r : rows)
      if (r.finished)
        args.push_back(provenance::format_float(r.alpha) + ":" +
                       provenance::format_float(r.coarse_mass_fraction) + ":" +
                       store.profiles_path(r.run_id).string());
    if (!args.empty()) {
      const std::string png = o.plot.empty() ? default_plot(store, rows) : o.plot;
      std::filesystem::create_directories(std::filesystem::path(png).parent_path());
      args.insert(args.begin(), {"-o", png});
      std::fflush(stdout);
      if (run_python_script("chute sweep", "chute_sweep_plot.py", args) != 0) ++failures;
    }
  }
  return failures;
}

provenance::Batch sweep_batch(const storage::RunStore& store,
                              const std::vector<provenance::SweepPoint>& points) {
  std::vector<provenance::BatchPoint> batch;
  for (std::size_t k = 0; k < points.size(); ++k) {
    // The same point twice in the grid (a repeated value) is one task.
    bool duplicate = false;
    for (const auto& b : batch) duplicate = duplicate || b.run_id == points[k].run_id;
    if (duplicate) continue;
    batch.push_back({batch.size(), points[k].alpha, points[k].coarse_mass_fraction,
                     points[k].run_id, provenance::describe(points[k].manifest)});
  }
  return provenance::make_batch(store, "sweep", std::move(batch));
}

int sweep(const SweepOptions& o) {
  if (o.status + o.gather + o.slurm.slurm > 1)
    throw std::invalid_argument("--slurm, --status and --gather are separate steps: give one");
  if (o.json && !o.status) throw std::invalid_argument("--json goes with --status");
  if (o.status && o.manifest.empty()) {
    const storage::RunStore store = open_store(o.store);
    return print_batch_status(store, provenance::list_batches(store), o.json);
  }
  const auto points = planned_points(o);
  refuse_output_inside_store(o.plot, o.store);
  storage::RunStore store = open_store(o.store);
  if (o.status) return print_batch_status(store, {sweep_batch(store, points)}, o.json);
  if (o.slurm.slurm) {
    if (o.jobs != 1 || o.threads != 0)
      throw std::invalid_argument(
          "--jobs and --threads are for a sweep run here; on Slurm every point is its own task "
          "and --cpus-per-task sets its threads");
    return submit_batch(store, sweep_batch(store, points), o.slurm.request);
  }
  if (o.gather) {
    std::vector<provenance::SweepRow> rows;
    for (const auto& p : points) {
      provenance::SweepRow row;
      row.alpha = p.alpha;
      row.coarse_mass_fraction = p.coarse_mass_fraction;
      row.run_id = p.run_id;
      provenance::read_results(store, row);
      rows.push_back(std::move(row));
    }
    return report(store, rows, o) == 0 ? 0 : 1;
  }

  // Children share the cores: unless told, each gets its share of them.
  const provenance::SweepOptions options = local_sweep_options(o.jobs, o.threads);
  const auto rows = provenance::run_sweep(store, points, options);
  const int failures = report(store, rows, o);
  for (const auto& r : rows)
    if (!r.log_tail.empty())
      std::fprintf(stderr, "run %s (alpha=%s, f_c=%s) failed; the end of its output:\n%s",
                   r.run_id.substr(0, 12).c_str(), provenance::format_float(r.alpha).c_str(),
                   provenance::format_float(r.coarse_mass_fraction).c_str(), r.log_tail.c_str());
  return failures == 0 ? 0 : 1;
}

}  // namespace

void register_sweep(CLI::App& app) {
  auto* cmd = app.add_subcommand("sweep", "Run a manifest over a grid of alpha and f_c values");
  auto o = std::make_shared<SweepOptions>();
  cmd->add_option("manifest", o->manifest,
                  "Manifest (TOML) the points start from (required but with --status)");
  cmd->add_option("--alpha", o->alpha, "Values of particles.alpha: 2,4 or START:STOP:STEP");
  cmd->add_option("--fc", o->fc,
                  "Values of particles.coarse_mass_fraction: 0.3,0.5 or START:STOP:STEP");
  cmd->add_option("--jobs", o->jobs, "Runs at once (default 1)")->check(whole_number_at_least(1));
  cmd->add_option("--threads", o->threads,
                  "OpenMP threads per run (default: the cores divided by --jobs)")
      ->check(thread_count());
  cmd->add_option("-o,--plot", o->plot,
                  "Figure of the sweep (default: STORE/plots/sweep-<points>.png)");
  cmd->add_flag("--no-plot", o->no_plot, "Skip the figure");
  add_slurm_options(cmd, o->slurm);
  cmd->add_flag("--status", o->status,
                "State of the sweep's points in the store and in Slurm (every Slurm batch of "
                "the store without a manifest)");
  cmd->add_flag("--json", o->json, "With --status: one JSON array of the batches and points");
  cmd->add_flag("--gather", o->gather,
                "Table and figure of a sweep run elsewhere (--slurm), from the store");
  add_store_option(cmd, o->store);
  cmd->callback([o] { set_exit_code(sweep(*o)); });
}

}  // namespace chute::cli
