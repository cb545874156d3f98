// The engine's inside, shared by the files that implement Simulation (core/simulation*.cpp):
// the particles in memory order, the wall contacts, the rank's part of a decomposition, the
// parts that own their own state (the integrator, the pair lists, the pair phase:
// core/integrator.hpp, pair_lists.hpp, pair_phase.hpp), and the order in which a step calls
// them. Not for use outside core/: the public face is core/simulation.hpp.
//
//   simulation_steps.cpp   parameters, start, velocity-Verlet step
//   simulation_lists.cpp   when and how the lists are rebuilt (particles re-sorted or
//                          redistributed, histories carried), the threads' splits
//   simulation_forces.cpp  the pair phase's call, fixed-order gather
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
#include "core/candidate_scan.hpp"
#include "core/contact_batch.hpp"
#include "core/contact_gather.hpp"
#include "core/contact_kernel.hpp"
#include "core/integrator.hpp"
#include "core/kick_drift.hpp"
#include "core/neighbor_list.hpp"
#include "core/pair_lists.hpp"
#include "core/pair_phase.hpp"
#include "core/rank_part.hpp"
#include "core/simulation.hpp"
#include "core/work_split.hpp"

namespace chute::core {

// Throws std::invalid_argument naming the first bad parameter.
void check_params(const SimulationParams& sp);

struct Simulation::Impl {
  // Over several ranks: the communicator and this rank's part in it. Alone: a serial
  // communicator and no decomposition; every particle is owned.
  enum class Role { alone, leader, follower };
  std::shared_ptr<Comm> comm;
  Role role = Role::alone;
  std::uint64_t handle = 0;  // the leader's name for this engine on the followers
  // Over several ranks: the sub-domains, this rank's neighbours and the halo
  // (core/rank_part.hpp); alone, none.
  std::optional<RankPart> rank;
  std::size_t n_own = 0;      // p[0, n_own) are owned here, the rest are ghosts
  std::size_t total_particles = 0;  // of the whole pile (every rank's), from the initial state
  mutable State gathered;  // the leader's copy of the whole state for particles()

  bool distributed() const { return rank.has_value(); }

  SimulationParams params;
  ContactCoefficients coef{};
  std::uint64_t step = 0;
  Box box;
  Particles p;                                   // memory order
  std::vector<std::uint32_t> index_of_id_order;  // k-th smallest id -> memory index

  // velocity Verlet: its constants, its threads' split and the deferred closing kick
  Integrator integrator;

  // The outer and inner pair lists and the contact state on them (core/pair_lists.hpp).
  PairLists lists;
  // The outer list's skin (params.skin, or as next_outer_skin adapts it), the step of its
  // last build, and the pile's largest radius (the skin's cap depends on it).
  double outer_skin = 0.0;
  std::uint64_t last_outer_build = 0;
  double largest_radius = 0.0;
  // Whether the ghost update overlaps the interior pairs (CHUTE_HALO_OVERLAP=0 turns it
  // off, for a comparison; the bits are the same either way).
  bool halo_overlap = true;

  // The per-particle gather's thread ranges, weighted by its cost at the last rebuild and
  // shifted by the threads' measured times (core/work_split.hpp); the pair phase and the
  // integrator keep their own (the integrator's weighted by the gather's cost: it learns
  // from its own times; the gather's learned shares put 1.6x the first thread's
  // integration on the second at alpha 1).
  WorkSplit gather_split;

  // The pair kernels, their tuner and per-thread scratch (core/pair_phase.hpp).
  PairPhase pair_phase;

  // flat wall contacts, per particle in memory order
  std::vector<Vec3> wall_history;
  std::vector<std::uint8_t> wall_touching;

  // histories waiting to be attached to the next list (from a restored State)
  std::vector<PairHistory> pending_pairs;
  std::vector<WallHistory> pending_wall;

  bool time_phases = false;  // benchmarks: accumulate stats.phase_seconds in step()
  SimulationStats stats;

  void set_params(const SimulationParams& sp);

  void index_ids();

  // Touching histories of the current list, keyed by ids (as seen by the lower id).
  void collect_histories(std::vector<PairHistory>& pair_out,
                         std::vector<WallHistory>& wall_out) const;

  // The outer list and everything on it, then the inner list from it.
  void rebuild();
  // The skin of the outer list about to be built: params.skin over ranks or when
  // params.adapt_skin is off; else grown by 1.4 when the last outer list lasted fewer
  // than 200 steps, shrunk by 1.4 when it lasted more than 1000, within [params.skin, the
  // largest skin the box admits: 0.5 d, less if a periodic side is shorter than
  // 2 (2 r_max + 0.5)]. A function of the rebuild schedule only, which is the same for
  // every thread count.
  double next_outer_skin();
  // The largest outer skin: params.skin over ranks or without adaptation, else 0.5 d or
  // what the box admits.
  double outer_skin_cap() const;
  // The largest inner skin the next inner list may have: half the outer skin while that
  // may still grow, else the outer skin (PairLists::adapt_inner_skin).
  double inner_skin_ceiling() const;
  // The inner list from the outer one, then weigh_work.
  void build_inner();
  // After a build: the threads' splits weighted by the new list's costs, and its stats.
  void weigh_work();

  // Whether a particle of this rank has moved more than inner_skin/2 since the last build
  // (the check kick_drift_wrap makes on the fly, for a force evaluation outside a step).
  bool moved_past_half_skin() const { return lists.moved_past_half_skin(p, n_own, box); }
  // What the lists need before the pair phase, `moved` being this rank's
  // moved_past_half_skin(): nothing, the inner list, or both. Over ranks, every rank
  // rebuilds when any one must.
  enum class ListUpdate { none, inner, outer };
  ListUpdate list_update(bool moved);

  // The pair phase over the inner list (PairPhase). `halo_in_flight`: a ghost update is
  // begun (begin_ghost_update); the interior pairs run while it travels.
  void evaluate_pairs(bool setup, bool halo_in_flight = false);

  // After a pair phase: marks the particles of every pair whose contact opened or closed.
  void mark_stale_entries();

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

  // The forces of the current positions; `moved` as for list_update.
  void compute_forces(bool setup, bool moved, PhaseClock& clock);

  // One velocity-Verlet step, its closing kick left pending; the phases are timed into
  // stats.phase_seconds when time_phases is set (benchmarks) and otherwise a branch per
  // phase.
  void step_once();

  // Takes the initial state (the whole pile, on every rank) and keeps this rank's part:
  // alone, everything; over ranks, the particles of its sub-domain and the histories keyed
  // by them. No communication, so a failure here is reported by agree(), not fatal.
  void init(const State& initial, const SimulationParams& sp);

  // ---- over several ranks ----

  // The cost of each owned particle by which the cuts move: a frozen one is skipped by the
  // integrator and the gather, a mobile one costs its candidate pairs (measured on the
  // list being replaced; coarse particles near fine ones are the expensive ones).
  std::vector<std::uint64_t> cut_costs() const;

  // At a rebuild over ranks: new cuts, particles to their new owners (with their force,
  // images and the histories keyed by them), owned particles re-sorted for locality, then
  // ghosts from every sub-domain within the ghost width. Leaves pending_pairs and
  // pending_wall holding every history a local pair can need.
  void redistribute();

  // Where this rank's grids start (RankPart::bin_origin); alone, the whole box.
  BinOrigin bin_origin() const { return distributed() ? rank->bin_origin(box) : BinOrigin{}; }

  // Between rebuilds: the ghosts' new positions and velocities (RankPart), in halves around
  // the interior pairs, or whole where a list is rebuilt from the ghosts' positions.
  void begin_ghost_update() { rank->begin_ghost_update(p); }
  void finish_ghost_update() { rank->finish_ghost_update(p, n_own); }
  void update_ghosts() {
    begin_ghost_update();
    finish_ghost_update();
  }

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
