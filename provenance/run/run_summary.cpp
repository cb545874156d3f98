#include "provenance/run/run_summary.hpp"

#include <cmath>
#include <exception>
#include <limits>
#include <vector>

#include "experiments/batch_error.hpp"
#include "provenance/run/run_check.hpp"
#include "provenance/run/run_driver.hpp"
#include "storage/flow_start.hpp"
#include "storage/profiles_integrity.hpp"

namespace chute::provenance {

RunResults read_run_results(const std::filesystem::path& profiles, const storage::RunStatus& s) {
  storage::ReadOptions series_only;
  series_only.profiles_from_step = std::numeric_limits<std::uint64_t>::max();
  storage::verify_run_profiles(profiles, s);
  const auto data = storage::read_profiles(profiles, series_only);
  RunResults r;
  if (!data.profiles.empty()) {
    r.index_final = data.profiles.back().segregation.index_normalized;
    r.index_final_raw = data.profiles.back().segregation.index;
  }
  if (!data.summary) return r;
  const auto& sum = *data.summary;
  r.steady =
      std::isfinite(sum.steady.kinetic_energy_tolerance) ? (sum.steady.steady ? "yes" : "no") : "-";
  r.bursts = sum.bursts.size();
  r.flow_height = sum.flow_height;
  auto window_mean = [&](auto index_of) {
    double total = 0.0;
    std::size_t n = 0;
    for (const auto& tp : data.profiles)
      if (tp.time > sum.window_start_time && tp.time <= sum.window_end_time &&
          std::isfinite(index_of(tp.segregation))) {
        total += index_of(tp.segregation);
        ++n;
      }
    return n > 0 ? total / static_cast<double>(n) : experiments::kNaN;
  };
  r.index_window_mean = window_mean([](const auto& s) { return s.index_normalized; });
  r.index_window_mean_raw = window_mean([](const auto& s) { return s.index; });
  std::vector<double> t, index, raw;
  for (const auto& tp : data.profiles) {
    t.push_back(tp.time);
    index.push_back(tp.segregation.index_normalized);
    raw.push_back(tp.segregation.index);
  }
  r.index_window_error =
      experiments::batch_standard_error(t, index, sum.window_start_time, sum.window_end_time);
  r.index_window_error_raw =
      experiments::batch_standard_error(t, raw, sum.window_start_time, sum.window_end_time);
  return r;
}

std::string run_state(const storage::RunStatus& s) {
  return s.finished ? "finished" : s.failure ? "failed" : s.stop ? "stopped" : "unfinished";
}

RunSummary summarize_run(const storage::RunStore& store, const std::string& id, ReadResults which) {
  RunSummary r;
  r.run_id = id;
  // One damaged run is described as such; the caller still lists the others.
  if (const auto damage = run_damage(store, id)) {
    r.state = "damaged";
    r.damage = *damage;
    return r;
  }
  const storage::LogContents log = store.read_events(id);
  const storage::RunStatus s = storage::fold(log.events);
  r.state = run_state(s);
  r.last_step = s.last_step;
  r.fork = s.fork;
  r.failure = s.failure;
  r.stop = s.stop;
  r.created_ns = log.events.front().wall_time_ns;
  r.last_event_ns = log.events.back().wall_time_ns;
  r.checkpoints = s.checkpoints.size();
  if (const auto d = s.digest_at(s.last_step)) r.latest_digest = *d;
  const Manifest m = recorded_manifest(s);
  r.duration = m.run.duration;
  r.dt = m.run.dt;
  r.alpha = m.particles.alpha;
  r.coarse_mass_fraction = m.particles.coarse_mass_fraction;
  r.angle_deg = m.run.angle_deg;
  r.preset = m.preset;
  if (const auto start = storage::recorded_flow_start(store, s); start && s.last_step >= *start)
    r.flow_time = static_cast<double>(s.last_step - *start) * m.run.dt;
  const bool wanted = which == ReadResults::of_every_run || s.finished;
  if (wanted && !s.checkpoints.empty()) {
    try {
      r.results = read_run_results(store.profiles_path(id), s);
    } catch (const std::exception& e) {
      r.results_error = e.what();
    }
  }
  return r;
}

}  // namespace chute::provenance
