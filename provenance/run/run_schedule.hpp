// When things happen in a run, in whole steps: everything is scheduled by step number so a
// resumed run does exactly what the uninterrupted one did.
//
//   step 0 ........ flow_start_step (settled; tilt) ........ end_step
//   settling                     flowing: flow time t = (step - flow_start_step) * dt
//
// Each series (profiles, kinetic energy, checkpoints, snapshots) is taken at the nominal
// times the manifest names, k * every for k = 0, 1, ... while k * every <= duration, each
// at the step nearest to it: step_k = flow_start_step + round(t_k / dt). Rounding each
// time, never accumulating a rounded interval, is what keeps the last sample: with the
// tiny preset (duration 1, every 0.25, dt 1.5e-4) four rounded intervals of 1667 steps
// make 6668, one step past the end (6667), whereas round(1 / dt) is the end itself.
// Samples are labelled with t_k, not (step - flow_start_step) * dt: a sample scheduled at
// t = 5 says 5, not 4.99995; the two differ by at most dt / 2.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <optional>

#include "provenance/manifest/manifest.hpp"

namespace chute::provenance {

// A time interval in steps; 0 stays 0 (never).
inline std::uint64_t steps_of(double time, double dt) {
  return time > 0.0
             ? std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(time / dt)))
             : 0;
}

// k * every as the decimal number a person would write: the product printed to 15
// significant digits and read back, so 3 * 0.1 is 0.3 rather than 0.30000000000000004, and
// two series that meet (k * 0.03 and j * 0.09) label the meeting with the same bits.
inline double nominal_time(std::uint64_t k, double every) {
  char text[40];
  std::snprintf(text, sizeof text, "%.15g", static_cast<double>(k) * every);
  return std::strtod(text, nullptr);
}

// One series: samples at the nominal times k * every, from the flow start to end_step.
struct SampleSeries {
  double every = 0.0;  // flow time between samples; 0: never
  double dt = 1.0;
  std::uint64_t flow_start_step = 0;
  std::uint64_t end_step = 0;

  // An interval below one step samples every step (and labels it with the step's time).
  SampleSeries(double every_time, double step_dt, std::uint64_t flow_start, std::uint64_t end)
      : every(every_time > 0.0 ? std::max(every_time, step_dt) : 0.0),
        dt(step_dt),
        flow_start_step(flow_start),
        end_step(end) {}

  bool active() const { return every > 0.0; }
  double time_of(std::uint64_t k) const { return nominal_time(k, every); }
  std::uint64_t step_of(std::uint64_t k) const {
    return flow_start_step + static_cast<std::uint64_t>(std::llround(time_of(k) / dt));
  }

  // The index of the sample taken at step s, if one is.
  std::optional<std::uint64_t> index_at(std::uint64_t s) const {
    if (!active() || s < flow_start_step || s > end_step) return std::nullopt;
    const auto k = static_cast<std::uint64_t>(
        std::llround(static_cast<double>(s - flow_start_step) * dt / every));
    for (std::uint64_t c = k > 0 ? k - 1 : 0; c <= k + 1; ++c)
      if (step_of(c) == s) return c;
    return std::nullopt;
  }
  bool on(std::uint64_t s) const { return index_at(s).has_value(); }
  // The nominal time of the sample at step s (call only where on(s)).
  double time_at(std::uint64_t s) const { return time_of(*index_at(s)); }

  // The first sample step after s, or max() if none is left before end_step.
  std::uint64_t next_after(std::uint64_t s) const {
    constexpr std::uint64_t kNone = std::numeric_limits<std::uint64_t>::max();
    if (!active()) return kNone;
    if (s < flow_start_step) return step_of(0);
    auto k = static_cast<std::uint64_t>(
        std::floor(static_cast<double>(s - flow_start_step) * dt / every));
    k = k > 0 ? k - 1 : 0;
    while (step_of(k) <= s) ++k;
    const std::uint64_t next = step_of(k);
    return next <= end_step ? next : kNone;
  }

  // The last sample step at or before end_step.
  std::uint64_t last_step() const {
    if (!active() || end_step < flow_start_step) return flow_start_step;
    auto k = static_cast<std::uint64_t>(
        std::floor(static_cast<double>(end_step - flow_start_step) * dt / every));
    while (step_of(k + 1) <= end_step) ++k;
    while (k > 0 && step_of(k) > end_step) --k;
    return step_of(k);
  }
};

struct RunSchedule {
  std::uint64_t flow_start_step = 0;
  std::uint64_t end_step = 0;
  SampleSeries profiles, kinetic_energy, checkpoints, snapshots;

  RunSchedule(const Manifest& m, std::uint64_t flow_start)
      : flow_start_step(flow_start),
        end_step(flow_start + static_cast<std::uint64_t>(std::llround(m.run.duration / m.run.dt))),
        profiles(m.output.profile_every, m.run.dt, flow_start, end_step),
        kinetic_energy(m.output.kinetic_energy_every, m.run.dt, flow_start, end_step),
        checkpoints(m.run.checkpoint_every, m.run.dt, flow_start, end_step),
        snapshots(m.output.snapshot_every, m.run.dt, flow_start, end_step) {}

  // The step's flow time, for messages; samples carry their nominal time (time_at).
  double flow_time(std::uint64_t step, double dt) const {
    return static_cast<double>(step - flow_start_step) * dt;
  }
  bool is_checkpoint_step(std::uint64_t s) const { return s == end_step || checkpoints.on(s); }

  // The last step at which a profile is sampled (the summary window ends there).
  std::uint64_t last_profile_step() const { return profiles.last_step(); }
};

}  // namespace chute::provenance
