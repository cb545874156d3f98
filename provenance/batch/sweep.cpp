#include "provenance/batch/sweep.hpp"

#include <signal.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>

#include <toml++/toml.h>

#include "provenance/manifest/canonical.hpp"
#include "provenance/batch/child_processes.hpp"
#include "provenance/manifest/keys.hpp"
#include "provenance/run/scratch_dir.hpp"
#include "storage/profiles_h5.hpp"
#include "storage/profiles_integrity.hpp"

namespace chute::provenance {
namespace {

constexpr std::size_t kMaxValues = 10000;

double round12(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.12g", v);
  return std::strtod(buf, nullptr);
}

double number(const std::string& text, const std::string& option, const std::string& whole) {
  const auto v = parse_float(text);
  if (!v)
    throw std::invalid_argument(option + " \"" + whole + "\": \"" + text +
                                "\" is not a number; expected values like 2,4 or ranges "
                                "START:STOP:STEP like 0.1:0.9:0.1");
  return *v;
}

std::string label(double alpha, double fc) {
  return "alpha=" + format_float(alpha) + ", f_c=" + format_float(fc);
}

std::string read_text(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw ManifestError(file.string() + ": cannot open the manifest");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

const char* outcome_name(PointOutcome o) {
  switch (o) {
    case PointOutcome::done_before:
      return "done before";
    case PointOutcome::ran:
      return "ran";
    case PointOutcome::resumed:
      return "resumed";
    case PointOutcome::failed:
      return "failed";
    case PointOutcome::stopped:
      return "stopped";
    case PointOutcome::not_started:
      return "not started";
  }
  return "?";
}

std::vector<double> parse_sweep_values(const std::string& text, const std::string& option) {
  std::vector<double> values;
  std::stringstream items(text);
  for (std::string item; std::getline(items, item, ',');) {
    if (item.find(':') == std::string::npos) {
      values.push_back(round12(number(item, option, text)));
      continue;
    }
    std::vector<std::string> parts;
    std::stringstream p(item);
    for (std::string part; std::getline(p, part, ':');) parts.push_back(part);
    if (parts.size() != 3 || item.back() == ':')
      throw std::invalid_argument(option + " \"" + text + "\": range \"" + item +
                                  "\" must be START:STOP:STEP");
    const double start = number(parts[0], option, text), stop = number(parts[1], option, text),
                 step = number(parts[2], option, text);
    if (!(step > 0.0) || stop < start)
      throw std::invalid_argument(option + " \"" + text + "\": range \"" + item +
                                  "\" needs STEP > 0 and STOP >= START");
    const double n = std::floor((stop - start) / step + 1e-9);
    if (n + 1 > static_cast<double>(kMaxValues))
      throw std::invalid_argument(option + " \"" + text + "\": range \"" + item + "\" has over " +
                                  std::to_string(kMaxValues) + " values");
    // start + k * step, never accumulated, so the k-th value does not drift.
    for (std::size_t k = 0; k <= static_cast<std::size_t>(n); ++k)
      values.push_back(round12(start + static_cast<double>(k) * step));
  }
  if (values.empty()) throw std::invalid_argument(option + " \"" + text + "\": no value given");
  return values;
}

std::vector<SweepPoint> plan_sweep(const std::filesystem::path& manifest_file,
                                   const std::vector<double>& alphas,
                                   const std::vector<double>& fcs) {
  const std::string text = read_text(manifest_file);
  // Syntax and keys of the sweep manifest itself are reported as `chute run` would.
  if (!parse_manifest(text, manifest_file.string()).initial.lammps_data.empty())
    throw ManifestError(manifest_file.string() +
                        ": initial.lammps_data: a sweep varies alpha and f_c, which a data-file "
                        "start fixes; sweep manifests build their pile");
  toml::table doc = toml::parse(text, manifest_file.string());
  std::vector<SweepPoint> points;
  // Range errors name the option, not a line of the generated point manifest.
  Manifest probe;
  for (double alpha : alphas)
    if (std::string p = set_value(probe, "particles.alpha", alpha); !p.empty())
      throw ManifestError("--alpha " + format_float(alpha) + ": particles.alpha: " + p);
  for (double fc : fcs)
    if (std::string p = set_value(probe, "particles.coarse_mass_fraction", fc); !p.empty())
      throw ManifestError("--fc " + format_float(fc) + ": particles.coarse_mass_fraction: " + p);
  for (double alpha : alphas) {
    for (double fc : fcs) {
      toml::table point = doc;
      if (!point.contains("particles")) point.insert("particles", toml::table{});
      toml::table& particles = *point["particles"].as_table();
      particles.insert_or_assign("alpha", alpha);
      particles.insert_or_assign("coarse_mass_fraction", fc);
      std::ostringstream toml_text;
      toml_text << point;
      SweepPoint sp;
      sp.alpha = alpha;
      sp.coarse_mass_fraction = fc;
      sp.manifest = parse_manifest(
          toml_text.str(), manifest_file.string() + " (sweep point " + label(alpha, fc) + ")");
      sp.run_id = manifest_run_id(sp.manifest);
      points.push_back(std::move(sp));
    }
  }
  return points;
}

namespace {

void notify(const SweepOptions& options, const std::string& s) {
  if (options.notice) options.notice(s);
}

// The children a sweep starts, and the row of each: rows[row_of[i]] is commands[i]'s point.
struct PointCommands {
  std::vector<ChildCommand> commands;
  std::vector<std::size_t> row_of;
};

// The outcome of point k if it needs no child: finished in the store before, or the same
// point earlier in the grid (e.g. a repeated value), which runs once.
std::optional<PointOutcome> settled_outcome(const storage::RunStore& store,
                                            const std::vector<SweepPoint>& points, std::size_t k) {
  const SweepPoint& p = points[k];
  bool duplicate = false;
  for (std::size_t j = 0; j < k; ++j) duplicate = duplicate || points[j].run_id == p.run_id;
  if (store.has_run(p.run_id) && store.status(p.run_id).finished) return PointOutcome::done_before;
  if (duplicate) return PointOutcome::ran;
  return std::nullopt;
}

// The child for point k: `chute resume` of its run if the store has one, else `chute run`
// of its manifest (written to the scratch folder); the row's outcome says which.
ChildCommand point_command(const storage::RunStore& store, const SweepPoint& p, std::size_t k,
                           const std::filesystem::path& scratch, const SweepOptions& options,
                           SweepRow& row) {
  ChildCommand c;
  c.log = scratch / ("point-" + std::to_string(k) + ".log");
  if (store.has_run(p.run_id)) {
    row.outcome = PointOutcome::resumed;
    c.argv = {"chute", "resume", p.run_id};
  } else {
    row.outcome = PointOutcome::ran;
    const auto file = scratch / ("point-" + std::to_string(k) + ".toml");
    std::ofstream(file, std::ios::binary) << describe(p.manifest);
    // --continue: a run of this manifest started meanwhile (by hand, by another sweep)
    // is resumed, not refused.
    c.argv = {"chute", "run", file.string(), "--continue"};
  }
  c.argv.insert(c.argv.end(), {"--store", store.root().string()});
  if (options.threads > 0)
    c.argv.insert(c.argv.end(), {"--threads", std::to_string(options.threads)});
  return c;
}

// Fills every row's point and the outcome of those that need no child, and returns the
// children for the others.
PointCommands point_commands(const storage::RunStore& store, const std::vector<SweepPoint>& points,
                             const SweepOptions& options, const std::filesystem::path& scratch,
                             std::vector<SweepRow>& rows) {
  PointCommands todo;
  for (std::size_t k = 0; k < points.size(); ++k) {
    const SweepPoint& p = points[k];
    SweepRow& row = rows[k];
    row.alpha = p.alpha;
    row.coarse_mass_fraction = p.coarse_mass_fraction;
    row.run_id = p.run_id;
    if (const auto settled = settled_outcome(store, points, k)) {
      row.outcome = *settled;
      continue;
    }
    todo.commands.push_back(point_command(store, p, k, scratch, options, row));
    todo.row_of.push_back(k);
  }
  return todo;
}

// A notice per running point with the last line its log has so far.
void report_progress(const SweepOptions& options, const std::set<std::size_t>& running,
                     const PointCommands& todo, const std::vector<SweepRow>& rows) {
  for (std::size_t i : running) {
    std::string line = tail_of_file(todo.commands[i].log, 1);
    if (!line.empty() && line.back() == '\n') line.pop_back();
    const SweepRow& r = rows[todo.row_of[i]];
    notify(options, "  " + label(r.alpha, r.coarse_mass_fraction) + ": " + line);
  }
}

// Records a finished child's exit on its row and returns the notice that reports it.
std::string record_exit(SweepRow& r, int code, bool stop_sent, const std::filesystem::path& log) {
  r.exit_code = code;
  // A run stopped by the SIGTERM we sent exits 128 + SIGTERM after its checkpoint.
  const bool stopped = code == 128 + SIGTERM && stop_sent;
  if (stopped) {
    r.outcome = PointOutcome::stopped;
  } else if (code != 0) {
    r.outcome = PointOutcome::failed;
    r.log_tail = tail_of_file(log, 5);
  }
  return "point " + label(r.alpha, r.coarse_mass_fraction) +
         (code == 0  ? " done"
          : stopped ? " stopped with a checkpoint"
                    : " failed with exit status " + std::to_string(code));
}

// Runs the children, options.jobs at a time, with a notice as each starts and ends (and
// its progress if asked for); returns their exit codes.
std::vector<int> run_point_commands(const SweepOptions& options, const PointCommands& todo,
                                    std::vector<SweepRow>& rows) {
  bool stop_sent = false;
  std::set<std::size_t> running;
  auto last_progress = std::chrono::steady_clock::now();
  // Polled by run_children: the stop request, and the progress lines on their schedule.
  auto poll = [&] {
    const auto now = std::chrono::steady_clock::now();
    if (options.progress_every > 0.0 &&
        std::chrono::duration<double>(now - last_progress).count() >= options.progress_every) {
      last_progress = now;
      report_progress(options, running, todo, rows);
    }
    return stop_sent = stop_sent || (options.stop && options.stop());
  };
  return run_children(
      options.executable, todo.commands, options.jobs,
      [&](std::size_t i) {
        running.insert(i);
        const SweepRow& r = rows[todo.row_of[i]];
        notify(options, std::string(r.outcome == PointOutcome::resumed ? "resuming " : "running ") +
                            label(r.alpha, r.coarse_mass_fraction) + " as run " +
                            r.run_id.substr(0, 12));
      },
      [&](std::size_t i, int code) {
        running.erase(i);
        notify(options, record_exit(rows[todo.row_of[i]], code, stop_sent, todo.commands[i].log));
      },
      options.stop || options.progress_every > 0.0 ? std::function<bool()>(poll)
                                                   : std::function<bool()>{});
}

}  // namespace

std::vector<SweepRow> run_sweep(const storage::RunStore& store,
                                const std::vector<SweepPoint>& points,
                                const SweepOptions& options) {
  std::vector<SweepRow> rows(points.size());
  ScratchDir scratch("sweep");
  const PointCommands todo = point_commands(store, points, options, scratch.path(), rows);
  const auto codes = run_point_commands(options, todo, rows);
  for (std::size_t i = 0; i < codes.size(); ++i)
    if (codes[i] == kNotStarted) rows[todo.row_of[i]].outcome = PointOutcome::not_started;

  for (auto& row : rows) read_results(store, row);
  return rows;
}

void read_results(const storage::RunStore& store, SweepRow& row) {
  if (!store.has_run(row.run_id)) return;
  row.finished = store.status(row.run_id).finished;
  if (!row.finished) return;
  storage::ReadOptions ro;
  ro.profiles_from_step = std::numeric_limits<std::uint64_t>::max();  // series and summary
  const auto data = storage::read_verified_profiles(store, row.run_id, ro);
  if (!data.profiles.empty()) row.segregation_final = data.profiles.back().segregation.index;
  if (data.summary) row.flow_height = data.summary->flow_height;
}

}  // namespace chute::provenance
