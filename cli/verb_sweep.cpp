// chute sweep MANIFEST.toml --alpha 2,4 --fc 0.3:0.5:0.1 [--jobs N]: one run per (alpha,
// f_c) point, at most N `chute run` children at once; finished points are skipped and
// unfinished ones resumed (provenance/sweep.hpp). Ends with a table of the points and a
// figure of their segregation index (chute_sweep_plot.py), whose path it prints.
#include <cstdio>
#include <filesystem>
#include <string>
#include <thread>

#include "cli/option_checks.hpp"
#include "cli/output_path.hpp"
#include "cli/python_script.hpp"
#include "cli/store_option.hpp"
#include "cli/verbs.hpp"
#include "core/sha256.hpp"
#include "provenance/keys.hpp"
#include "provenance/sweep.hpp"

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

int sweep(const SweepOptions& o) {
  const auto alphas = provenance::parse_sweep_values(o.alpha, "--alpha");
  const auto fcs = provenance::parse_sweep_values(o.fc, "--fc");
  const auto points = provenance::plan_sweep(o.manifest, alphas, fcs);
  refuse_output_inside_store(o.plot, o.store);
  storage::RunStore store = open_store(o.store);
  provenance::SweepOptions options;
  options.executable = std::filesystem::read_symlink("/proc/self/exe");
  options.jobs = o.jobs;
  // Children share the cores: unless told, each gets its share of them.
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  options.threads =
      o.threads > 0
          ? o.threads
          : static_cast<int>(std::max<std::size_t>(1, cores / std::max<std::size_t>(1, o.jobs)));
  options.notice = [](const std::string& s) { std::fprintf(stderr, "%s\n", s.c_str()); };
  const auto rows = provenance::run_sweep(store, points, options);

  std::printf("%8s %8s  %-12s %10s %8s  %s\n", "alpha", "f_c", "run", "S (final)", "H", "status");
  int failures = 0;
  for (const auto& r : rows) {
    std::string status = provenance::outcome_name(r.outcome);
    if (r.outcome == provenance::PointOutcome::failed)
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
  cmd->add_option("manifest", o->manifest, "Manifest (TOML) the points start from")->required();
  cmd->add_option("--alpha", o->alpha, "Values of particles.alpha: 2,4 or START:STOP:STEP")
      ->required();
  cmd->add_option("--fc", o->fc,
                  "Values of particles.coarse_mass_fraction: 0.3,0.5 or START:STOP:STEP")
      ->required();
  cmd->add_option("--jobs", o->jobs, "Runs at once (default 1)")->check(whole_number_at_least(1));
  cmd->add_option("--threads", o->threads,
                  "OpenMP threads per run (default: the cores divided by --jobs)")
      ->check(whole_number_at_least(1));
  cmd->add_option("-o,--plot", o->plot,
                  "Figure of the sweep (default: STORE/plots/sweep-<points>.png)");
  cmd->add_flag("--no-plot", o->no_plot, "Skip the figure");
  add_store_option(cmd, o->store);
  cmd->callback([o] { set_exit_code(sweep(*o)); });
}

}  // namespace chute::cli
