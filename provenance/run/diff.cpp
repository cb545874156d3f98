#include "provenance/run/diff.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <stdexcept>

#include "experiments/batch_error.hpp"
#include "experiments/observables_average.hpp"
#include "experiments/observables_segregation.hpp"
#include "provenance/manifest/keys.hpp"
#include "storage/profiles_h5.hpp"
#include "storage/profiles_integrity.hpp"

namespace chute::provenance {
namespace {

double parse_number(const std::string& text, const std::string& whole) {
  const auto v = parse_float(text);
  if (!v)
    throw std::invalid_argument("--window \"" + whole + "\": \"" + text +
                                "\" is not a number; expected T1:T2 (flow times)");
  return *v;
}

std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string json_array(const std::vector<double>& v) {
  std::string out = "[";
  for (std::size_t k = 0; k < v.size(); ++k) {
    if (k) out += ',';
    out += json_number(v[k]);
  }
  return out + "]";
}

std::string json_run(const RunAverage& r) {
  return "{\"id\": \"" + r.run_id + "\", \"flow_height\": " + json_number(r.flow_height) +
         ", \"segregation_last\": " + json_number(r.segregation_last) +
         ", \"segregation_mean\": " + json_number(r.segregation_mean) +
         ", \"segregation_error\": " + json_number(r.segregation_error) +
         ", \"samples\": " + std::to_string(r.samples) +
         ", \"first_time\": " + json_number(r.first_time) +
         ", \"last_time\": " + json_number(r.last_time) + "}";
}

std::string json_curves(const experiments::AlignedCurves& c) {
  return "{\"x\": " + json_array(c.x) + ", \"a\": " + json_array(c.a) +
         ", \"b\": " + json_array(c.b) + "}";
}

}  // namespace

TimeWindow parse_time_window(const std::string& text) {
  const auto colon = text.find(':');
  if (colon == std::string::npos)
    throw std::invalid_argument("--window \"" + text + "\": expected T1:T2 (flow times)");
  TimeWindow w{parse_number(text.substr(0, colon), text),
               parse_number(text.substr(colon + 1), text)};
  if (!(w.from < w.to)) throw std::invalid_argument("--window \"" + text + "\": expected T1 < T2");
  return w;
}

std::vector<std::string> parse_field_list(const std::string& text) {
  std::vector<std::string> fields;
  std::size_t start = 0;
  while (start <= text.size()) {
    const auto comma = text.find(',', start);
    const std::string f =
        text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (!f.empty()) {
      experiments::profile_field_grid(experiments::Profile{}, f);  // throws for an unknown name
      fields.push_back(f);
    }
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (fields.empty()) throw std::invalid_argument("--field \"" + text + "\": no field named");
  return fields;
}

RunAverage run_average(const storage::RunStore& store, const std::string& run_id,
                       const std::optional<TimeWindow>& window) {
  const auto path = store.profiles_path(run_id);
  if (!std::filesystem::is_regular_file(path))
    throw std::runtime_error("run " + run_id + " has no profiles yet (" + path.string() + ")");
  // First the series only (cheap), to choose the samples; then their profiles.
  storage::ReadOptions series_only;
  series_only.profiles_from_step = std::numeric_limits<std::uint64_t>::max();
  storage::verify_run_profiles(path, store.status(run_id));
  const storage::ProfilesData series = storage::read_profiles(path, series_only);
  if (series.profiles.empty())
    throw std::runtime_error("run " + run_id + " has no profile samples yet");

  std::vector<bool> chosen(series.profiles.size());
  // The steady-state test's window: the summary's, or the given one (closed at its start).
  experiments::AveragingWindow steady_window;
  if (window) {
    steady_window = experiments::AveragingWindow::from_time(
        window->to, window->to - window->from + series.meta.dt, series.meta.dt);
    for (std::size_t k = 0; k < chosen.size(); ++k)
      chosen[k] = series.profiles[k].time >= window->from && series.profiles[k].time <= window->to;
  } else {
    const auto w = experiments::AveragingWindow::from_time(
        series.profiles.back().time, series.meta.average_window, series.meta.dt);
    for (std::size_t k = 0; k < chosen.size(); ++k) chosen[k] = w.contains(series.profiles[k].time);
    steady_window = w;
  }
  std::uint64_t first_step = std::numeric_limits<std::uint64_t>::max();
  for (std::size_t k = 0; k < chosen.size(); ++k)
    if (chosen[k]) first_step = std::min(first_step, series.profiles[k].step);
  if (first_step == std::numeric_limits<std::uint64_t>::max())
    throw std::runtime_error(
        "run " + run_id + " has no profile sample in the window " + std::to_string(window->from) +
        ":" + std::to_string(window->to) +
        " (its samples span t = " + std::to_string(series.profiles.front().time) + " to " +
        std::to_string(series.profiles.back().time) + ")");

  storage::ReadOptions from;
  from.profiles_from_step = first_step;
  // Verified again: the file is read a second time and may have been republished since.
  const storage::ProfilesData data = storage::read_verified_profiles(store, run_id, from);
  RunAverage r;
  r.run_id = run_id;
  experiments::ProfileAccumulator acc;
  double index_sum = 0.0;
  std::size_t index_count = 0;
  std::vector<double> index_times, index_values;
  for (std::size_t k = 0; k < data.profiles.size() && k < chosen.size(); ++k) {
    if (!chosen[k]) continue;
    const auto& s = data.profiles[k];
    if (acc.count() == 0) r.first_time = s.time;
    acc.add(s.profile);
    r.last_time = s.time;
    r.segregation_last = s.segregation.index;
    if (std::isfinite(s.segregation.index)) {
      index_sum += s.segregation.index;
      ++index_count;
    }
    index_times.push_back(s.time);
    index_values.push_back(s.segregation.index);
  }
  r.samples = acc.count();
  r.average = acc.mean();
  r.flow_height = experiments::flow_height(r.average);
  if (index_count > 0) r.segregation_mean = index_sum / static_cast<double>(index_count);
  // over the averaged samples, all of them (they were chosen above)
  const double all = std::numeric_limits<double>::infinity();
  r.segregation_error = experiments::batch_standard_error(index_times, index_values, -all, all);
  const double span = window || steady_window.unlimited(series.profiles.front().time)
                          ? r.last_time - r.first_time
                          : steady_window.width;
  r.steady = experiments::steady_state(series.profiles, series.kinetic_energy, steady_window, span,
                                       experiments::SteadyOptions{});
  return r;
}

DiffReport diff_runs(const storage::RunStore& store, const std::string& run_a,
                     const std::string& run_b, const std::vector<std::string>& fields,
                     const std::optional<TimeWindow>& window) {
  DiffReport report;
  report.a = run_average(store, run_a, window);
  report.b = run_average(store, run_b, window);
  for (const auto& f : fields)
    report.fields.push_back(experiments::diff_field(report.a.average, report.a.flow_height,
                                                    report.b.average, report.b.flow_height, f));
  return report;
}

void write_diff_json(const DiffReport& report, const std::filesystem::path& file) {
  std::ofstream out(file, std::ios::binary);
  if (!out) throw std::runtime_error("cannot write " + file.string());
  out << "{\"a\": " << json_run(report.a) << ",\n \"b\": " << json_run(report.b)
      << ",\n \"fields\": [";
  for (std::size_t k = 0; k < report.fields.size(); ++k) {
    const auto& f = report.fields[k];
    out << (k ? ",\n  " : "\n  ") << "{\"name\": \"" << f.field
        << "\", \"l2_z\": " << json_number(f.l2_z) << ", \"max_z\": " << json_number(f.max_z)
        << ", \"l2_scaled\": " << json_number(f.l2_scaled)
        << ", \"max_scaled\": " << json_number(f.max_scaled)
        << ", \"on_z\": " << json_curves(f.on_z) << ", \"on_scaled\": " << json_curves(f.on_scaled)
        << "}";
  }
  out << "]}\n";
  if (!out) throw std::runtime_error("cannot write " + file.string());
}

}  // namespace chute::provenance
