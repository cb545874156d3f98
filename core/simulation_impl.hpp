// The engine's inside, shared by the files that implement Simulation (core/simulation*.cpp):
// its state (particles in memory order, the Verlet list and the contact histories on it,
// the rank's part of a decomposition) and the steps that act on it. Not for use outside
// core/: the public face is core/simulation.hpp.
//
//   simulation_steps.cpp   parameters, start, velocity-Verlet step
//   simulation_forces.cpp  neighbour list, pair kernel, fixed-order gather
//   simulation_ranks.cpp   over several ranks: cuts, migration, ghosts, gathers
//   simulation.cpp         the public class and the calls the leader sends to followers
#pragma once

#include <omp.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/comm.hpp"
#include "core/contact_kernel.hpp"
#include "core/decomposition.hpp"
#include "core/neighbor_list.hpp"
#include "core/simulation.hpp"
#include "core/work_split.hpp"

namespace chute::core {

// Where a particle's gather finds one of its contacts: the pair slot and which side of the
// pair it is on (the force on j is minus the slot's force).
struct GatherEntry {
  std::uint32_t slot;
  std::uint32_t is_j;
};

struct PairRecord {
  std::uint32_t i, j;
  double radsum;  // r_i + r_j
  double eta_n;   // beta sqrt(k_n m_eff), fixed for the pair's lifetime in the list
};

// A pair's relative motion as the contact law takes it: vr = v_i - v_j and
// wr = r_i w_i + r_j w_j. Made once per loop from the particles' arrays, so that their
// addresses stay in registers however the loop's byte stores alias.
struct RelativeMotion {
  const Vec3* v;
  const Vec3* w;
  const double* r;
  explicit RelativeMotion(const Particles& p)
      : v(p.velocity.data()), w(p.angular_velocity.data()), r(p.radius.data()) {}
  void operator()(std::uint32_t i, std::uint32_t j, double vr[3], double wr[3]) const {
    vr[0] = v[i].x() - v[j].x(), vr[1] = v[i].y() - v[j].y(), vr[2] = v[i].z() - v[j].z();
    wr[0] = r[i] * w[i].x() + r[j] * w[j].x();
    wr[1] = r[i] * w[i].y() + r[j] * w[j].y();
    wr[2] = r[i] * w[i].z() + r[j] * w[j].z();
  }
};

// Below this many items a loop runs on one thread: a parallel region costs more than it
// saves, and far more when the cores are shared with other work.
inline constexpr std::size_t kParallelMin = 2048;

// Runs body(k) for every item of `split`, each thread over its own contiguous range.
template <class Body>
void for_each_item(const WorkSplit& split, Body&& body) {
#pragma omp parallel if (split.size() > kParallelMin)
  {
    const auto [first, last] = split.range(omp_get_thread_num(), omp_get_num_threads());
    for (std::size_t k = first; k < last; ++k) body(k);
  }
}

// Throws std::invalid_argument naming the first bad parameter.
void check_params(const SimulationParams& sp);

// The order of pair histories keyed by ids: by the lower id, then the higher.
inline bool id_pair_less(const PairHistory& a, const PairHistory& b) {
  return a.id_a != b.id_a ? a.id_a < b.id_a : a.id_b < b.id_b;
}

struct Simulation::Impl {
  // Over several ranks: the communicator, this rank's part in it and the sub-domains.
  // Alone: a serial communicator and no decomposition; every particle is owned.
  enum class Role { alone, leader, follower };
  std::shared_ptr<Comm> comm;
  Role role = Role::alone;
  std::uint64_t handle = 0;  // the leader's name for this engine on the followers
  std::optional<Decomposition> domain;
  double largest_radius = 0;  // of the whole pile: the ghost width is 2 of it + skin
  std::size_t n_own = 0;      // p[0, n_own) are owned here, the rest are ghosts
  // Per destination rank, the owned particles it holds as ghosts, in the order it stores
  // them (fixed between rebuilds, so a step's update is positions and velocities only).
  std::vector<std::vector<std::uint32_t>> ghost_send;
  mutable State gathered;  // the leader's copy of the whole state for particles()

  bool distributed() const { return domain.has_value(); }

  SimulationParams params;
  ContactCoefficients coef{};
  std::uint64_t step = 0;
  Box box;
  Particles p;                                   // memory order
  std::vector<std::uint32_t> index_of_id_order;  // k-th smallest id -> memory index

  // per-particle integration constants (same expressions as LAMMPS fix nve/sphere)
  std::vector<double> dtf_over_m;
  std::vector<double> dtf_rot_over_i;

  // Verlet list and the contact state that lives on it
  NeighborList neighbors;
  std::vector<PairRecord> pairs;
  std::vector<double> history;  // 3 per pair, as seen by pairs[k].i
  std::vector<std::uint8_t> touching;
  std::vector<ContactResult> slots;
  std::vector<std::uint32_t> gather_start;
  std::vector<GatherEntry> gather;
  std::vector<Vec3> position_at_build;
  bool list_valid = false;

  // Thread ranges of the per-pair, per-particle gather and integration loops, weighted by
  // their cost at the last rebuild (core/work_split.hpp).
  WorkSplit pair_split, gather_split, kick_split;

  // flat wall contacts, per particle in memory order
  std::vector<Vec3> wall_history;
  std::vector<std::uint8_t> wall_touching;

  // histories waiting to be attached to the next list (from a restored State)
  std::vector<PairHistory> pending_pairs;
  std::vector<WallHistory> pending_wall;

  bool time_phases = false;  // benchmarks: accumulate stats.phase_seconds in step()
  SimulationStats stats;

  void set_params(const SimulationParams& sp);

  void integration_constants();

  double eta_for(std::uint32_t i, std::uint32_t j) const {
    const double m_eff = effective_mass(p.mass[i], p.mass[j], p.frozen[i], p.frozen[j]);
    return coef.damping_factor * std::sqrt(m_eff * coef.k_n);
  }

  void index_ids();

  // Touching histories of the current list, keyed by ids (as seen by the lower id).
  void collect_histories(std::vector<PairHistory>& pair_out,
                         std::vector<WallHistory>& wall_out) const;

  void rebuild();

  // Per particle, its pair slots ordered by partner id: the fixed summation order.
  void build_gather_lists();

  // Relative costs measured on the chute benchmark: a touching pair costs about five
  // times an open one; a frozen particle is skipped by the integrator and the gather.
  void split_work();

  bool list_needs_rebuild() const;

  // The pair phase: PairKernel::fused or ::batched, as params.pair_kernel and the tuner say.
  void evaluate_pairs(bool setup);
  // Returns the touching pairs' count. Both keep the list's invariant: an open pair's
  // spring is zero.
  std::size_t evaluate_pairs_fused(bool setup);
  std::size_t evaluate_pairs_batched(bool setup);

  // PairKernel::automatic: after each rebuild, the first evaluations alternate the two
  // paths and are timed (the very first, on caches the rebuild has stirred, is not);
  // then the path with the faster best evaluation runs until the next rebuild.
  struct PairKernelTuner {
    static constexpr int kTimedSteps = 16;
    int evaluations = 0;  // since the rebuild
    double seconds[2] = {1e300, 1e300};  // fastest evaluation: fused, batched
    bool batched = false;
  } tuner;

  // Sums each particle's contacts in partner-id order, then the wall, then gravity.
  void gather_forces(bool setup);

  // The step's phases, timed into stats.phase_seconds when time_phases is set (benchmarks)
  // and otherwise a branch per phase: one sequence of calls serves both.
  struct PhaseClock {
    SimulationStats::PhaseSeconds* out;  // nullptr: not timing
    std::chrono::steady_clock::time_point last;
    explicit PhaseClock(SimulationStats::PhaseSeconds* o) : out(o) {
      if (out) last = std::chrono::steady_clock::now();
    }
    void lap(double SimulationStats::PhaseSeconds::*phase) {
      if (!out) return;
      const auto now = std::chrono::steady_clock::now();
      out->*phase += std::chrono::duration<double>(now - last).count();
      last = now;
    }
  };

  void compute_forces(bool setup, PhaseClock& clock);

  // Half a step of force on particle k's velocity, and of torque on its spin (the
  // expressions of LAMMPS fix nve/sphere).
  void kick_velocity(std::size_t k) {
    const double a = dtf_over_m[k];
    Vec3& v = p.velocity[k];
    const Vec3& f = p.force[k];
    v = Vec3(v.x() + a * f.x(), v.y() + a * f.y(), v.z() + a * f.z());
  }
  void kick_spin(std::size_t k) {
    const double b = dtf_rot_over_i[k];
    Vec3& w = p.angular_velocity[k];
    const Vec3& t = p.torque[k];
    w = Vec3(w.x() + b * t.x(), w.y() + b * t.y(), w.z() + b * t.z());
  }
  void half_kick();

  // Half kick and drift together (LAMMPS initial_integrate), then the periodic wrap, which
  // happens every step so that positions are always in their canonical image.
  void kick_drift_wrap();

  // One velocity-Verlet step; the phases are timed into stats.phase_seconds when
  // time_phases is set (benchmarks) and otherwise a branch per phase.
  void step_once();

  // Takes the initial state (the whole pile, on every rank) and keeps this rank's part:
  // alone, everything; over ranks, the particles of its sub-domain and the histories keyed
  // by them. No communication, so a failure here is reported by agree(), not fatal.
  void init(const State& initial, const SimulationParams& sp);

  // ---- over several ranks ----

  // Keeps particles [0, n) of p (the owned ones), dropping the ghosts.
  void keep_first(std::size_t n);

  // Moves the cuts by the cost of each owned particle: a frozen one is skipped by the
  // integrator and the gather, a mobile one costs its candidate pairs (measured on the
  // list being replaced; coarse particles near fine ones are the expensive ones). Integer
  // costs summed over ranks exactly, so every rank places the same cuts.
  void balance_cuts();

  // At a rebuild over ranks: new cuts, particles to their new owners (with their force,
  // images and the histories keyed by them), owned particles re-sorted for locality, then
  // ghosts from every sub-domain within the ghost width. Leaves pending_pairs and
  // pending_wall holding every history a local pair can need.
  void redistribute();

  // Between rebuilds: the ghosts' new positions and velocities, in the order of the last
  // rebuild's exchange. Exact bits, so a pair split over two ranks sees the same inputs.
  void update_ghosts();

  // This rank's owned particles and the histories it reports, as a message.
  std::string local_part() const;

  // The whole state on the leader (empty elsewhere), merged in id order.
  State gather_state() const;

  // Kinetic energy of one owned particle: the single-process sum's term, bit for bit.
  double energy_of(std::size_t k) const {
    const double m = p.mass[k], r = p.radius[k];
    return 0.5 * m * p.velocity[k].squaredNorm() +
           0.5 * 0.4 * m * r * r * p.angular_velocity[k].squaredNorm();
  }

  // Over ranks: every rank's (id, term) pairs, summed on the leader in id order, the order
  // of the single-process sum (0 elsewhere).
  double gather_kinetic_energy() const;
};

}  // namespace chute::core
