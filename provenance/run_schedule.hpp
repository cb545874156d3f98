// When things happen in a run, in whole steps: everything is scheduled by step number so a
// resumed run does exactly what the uninterrupted one did.
//
//   step 0 ........ flow_start_step (settled; tilt) ........ end_step
//   settling                     flowing: flow time t = (step - flow_start_step) * dt
#pragma once

#include <cmath>
#include <cstdint>

#include "provenance/manifest.hpp"

namespace chute::provenance {

// A time interval in steps; 0 stays 0 (never).
inline std::uint64_t steps_of(double time, double dt) {
  return time > 0.0
             ? std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(time / dt)))
             : 0;
}

struct RunSchedule {
  std::uint64_t flow_start_step = 0;
  std::uint64_t end_step = 0;
  std::uint64_t profile_every = 0;
  std::uint64_t kinetic_energy_every = 0;
  std::uint64_t checkpoint_every = 0;
  std::uint64_t snapshot_every = 0;

  RunSchedule(const Manifest& m, std::uint64_t flow_start)
      : flow_start_step(flow_start),
        end_step(flow_start + static_cast<std::uint64_t>(std::llround(m.run.duration / m.run.dt))),
        profile_every(steps_of(m.output.profile_every, m.run.dt)),
        kinetic_energy_every(steps_of(m.output.kinetic_energy_every, m.run.dt)),
        checkpoint_every(steps_of(m.run.checkpoint_every, m.run.dt)),
        snapshot_every(steps_of(m.output.snapshot_every, m.run.dt)) {}

  double flow_time(std::uint64_t step, double dt) const {
    return static_cast<double>(step - flow_start_step) * dt;
  }
  bool is_profile_step(std::uint64_t s) const { return on(s, profile_every); }
  bool is_kinetic_energy_step(std::uint64_t s) const { return on(s, kinetic_energy_every); }
  bool is_snapshot_step(std::uint64_t s) const { return on(s, snapshot_every); }
  bool is_checkpoint_step(std::uint64_t s) const {
    return s == end_step || on(s, checkpoint_every);
  }

  // The last step at which a profile is sampled (the summary window ends there).
  std::uint64_t last_profile_step() const {
    if (profile_every == 0) return flow_start_step;
    return flow_start_step + (end_step - flow_start_step) / profile_every * profile_every;
  }

  // The first step after `s` at which anything is recorded (or `limit`).
  std::uint64_t next_event(std::uint64_t s, std::uint64_t limit) const {
    std::uint64_t next = limit;
    for (std::uint64_t every :
         {profile_every, kinetic_energy_every, checkpoint_every, snapshot_every}) {
      if (every == 0) continue;
      const std::uint64_t k = (s - flow_start_step) / every + 1;
      next = std::min(next, flow_start_step + k * every);
    }
    return std::min(next, end_step);
  }

 private:
  bool on(std::uint64_t s, std::uint64_t every) const {
    return s >= flow_start_step && s <= end_step && every > 0 && (s - flow_start_step) % every == 0;
  }
};

}  // namespace chute::provenance
