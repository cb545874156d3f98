// The engine's velocity-Verlet integrator (LAMMPS fix nve/sphere): its per-particle
// constants, its threads' split of the particles, and the closing half kick it defers.
//
// A step's closing half kick (final_integrate) needs only the step's new force, and the next
// step's opening half kick uses the same force: so within a run of steps the closing kick
// waits for the next step's pass over the velocities, which gives both (core/kick_drift.hpp),
// and the run's last one is given when the run ends (give_closing_kick). Between runs no
// kick is pending: everything that reads the state sees the velocities of the step's end.
#pragma once

#include <cstddef>
#include <vector>

#include "core/kick_drift.hpp"
#include "core/state.hpp"
#include "core/work_split.hpp"

namespace chute::core {

class Integrator {
 public:
  // dt/2 / m and dt/2 / I (I = 0.4 m r^2) of every particle of p, after the particles or
  // dt changed.
  void set_constants(const Particles& p, double dt);
  // The constants follow the particles when they are reordered (Particles::permute).
  void permute(const std::vector<std::size_t>& order);

  // The pending closing kick, half kick and drift together (LAMMPS initial_integrate), then
  // the periodic wrap, on the first split().size() particles (the owned ones). `built`: the
  // positions at the last list build, or nullptr (no list); returns whether some particle
  // has moved more than skin/2 from there.
  bool kick_drift_wrap(Particles& p, const Box& box, double dt, const Vec3* built, double skin);
  // After a step's forces: its closing half kick waits for the next kick_drift_wrap.
  void defer_closing_kick() { closing_kick_pending_ = true; }
  // Gives a deferred closing kick now (a run of steps ends); nothing if none is pending.
  void give_closing_kick(Particles& p);
  bool closing_kick_pending() const { return closing_kick_pending_; }

  // The particle arrays with these constants, as the gather reads them.
  ParticleArrays arrays(Particles& p) const { return ParticleArrays(p, dtf_over_m_, dtf_rot_over_i_); }

  // The threads' ranges over the owned particles, weighted at each list build by the
  // gather's cost, so that each thread integrates about the particles whose forces it has
  // just written (a split by a cost of its own took 0.084 s against 0.052 s per 1000
  // two-thread steps at alpha 1), then learning from its own times.
  WorkSplit& split() { return split_; }

 private:
  std::vector<double> dtf_over_m_, dtf_rot_over_i_;
  WorkSplit split_;
  bool closing_kick_pending_ = false;
};

}  // namespace chute::core
