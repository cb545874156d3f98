// The DEM engine: advances a State by velocity-Verlet steps under the contact law.
//
// Determinism contract (see README "Determinism"): the force and torque on a particle are
// the sum of its contact contributions in increasing partner-id order (the flat wall counts
// as the last partner), then gravity. Each pair is evaluated once into its own slot; no
// atomics, no reductions feed the dynamics. Periodic wrapping happens every step, so the
// neighbor-rebuild schedule and the memory order never change a bit. The result is the
// same for any thread count and after any checkpoint/restart, and for any number of MPI
// ranks (README "Determinism across ranks").
//
// Over several ranks (a world communicator of size > 1, core/comm.hpp) rank 0 holds the
// Simulation its caller sees, the leader; each public call is sent to the other ranks,
// which hold the rest of the domain and follow in serve_simulations(). The calls that
// read the whole state (state, particles, kinetic_energy) gather it onto the leader;
// owned_sums and kinetic_energy_exact reduce per-rank sums instead.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/comm.hpp"
#include "core/contact_law.hpp"
#include "core/exact_sum.hpp"
#include "core/state.hpp"
#include "core/state_check.hpp"

namespace chute::core {

// How the pair phase evaluates the touching pairs. Both ways give the same bits (the tests
// compare them): `fused` tests each candidate and evaluates a touching one at once, scalar;
// `batched` lists a block's touching pairs and evaluates them a vector at a time in SIMD
// lanes (eight with AVX-512, four otherwise: core/contact_batch.hpp), which pays where many candidates touch. `automatic` times both
// after every neighbour-list rebuild and keeps the faster until the next.
enum class PairKernel : std::uint8_t { automatic = 0, fused = 1, batched = 2 };

struct SimulationParams {
  ContactParams contact;
  Vec3 gravity = Vec3(0.0, 0.0, -1.0);  // acceleration, computed once by the caller
  double dt = 5.0e-5;
  // Verlet skin in fine diameters. Affects speed only, never the trajectory.
  double skin = 0.15;
  // Whether the outer list's skin follows the flow (Simulation::Impl::next_outer_skin):
  // from `skin` it grows while the outer lists last few steps (a fast, dilute flow, where
  // a fixed 0.15 d spent 60 % of the time rebuilding) and shrinks back while they last
  // long, at most to the 0.5 d margin of the periodic side rule (core/periodic_box.hpp).
  // Speed only, never the trajectory; alone only (over ranks the skin sets the ghost
  // width the decomposition was cut for, so it stays `skin`).
  bool adapt_skin = true;
  // Optional flat frozen wall z = wall_z with normal +z and the same contact law (m_eff = m).
  std::optional<double> wall_z;
  // Speed only, never the trajectory.
  PairKernel pair_kernel = PairKernel::automatic;
};

// Counters for progress displays and benchmarks; not part of the state.
struct SimulationStats {
  std::uint64_t neighbor_builds = 0;  // of the outer Verlet list (its skin: outer_skin)
  std::uint64_t inner_builds = 0;     // of the list the steps use, chosen from the outer
  double inner_skin = 0;              // that list's skin, tuned to the flow
  double outer_skin = 0;              // the outer list's skin at its last build
  std::size_t candidate_pairs = 0;    // pairs in that list
  std::size_t touching_pairs = 0;   // pairs in contact at the last force evaluation
  bool batched_pairs = false;       // the last force evaluation used PairKernel::batched
  // Over ranks: particles that changed owner at rebuilds (all ranks, cumulative), ghosts
  // held by this rank, the neighbours it exchanges with, and this rank's touching pairs
  // with a ghost (split over two ranks) at the last force evaluation.
  std::uint64_t migrated = 0;
  std::size_t ghosts = 0;
  std::size_t neighbour_ranks = 0;  // the ranks this one exchanges with (at most 8)
  std::size_t split_touching_pairs = 0;
  // Over ranks: force evaluations whose ghost update travelled while the pairs of owned
  // particles only (interior_pairs of the current list) were evaluated (cumulative).
  std::uint64_t overlapped_updates = 0;
  std::size_t interior_pairs = 0;
  // Wall-clock seconds spent by step() in each phase, accumulated while time_phases(true):
  // the closing and the first half kick, drift and rebuild check; neighbour rebuilds; pair
  // kernel; gather.
  struct PhaseSeconds {
    double integrate = 0, neighbor = 0, pairs = 0, gather = 0;
  } phase_seconds;
};

class Simulation {
 public:
  // Takes the state as it is, including its last forces and torques: a state restored
  // from a checkpoint continues exactly. A freshly built state should call
  // evaluate_forces() once before stepping (as LAMMPS does in its setup).
  // Over world_comm(): on one rank the engine of a single process; called on rank 0 of
  // several, the leader of a domain-decomposed engine (collective with serve_simulations).
  Simulation(const State& initial, const SimulationParams& params);
  // Over `comm`: serial_comm() gives a single-process engine on any rank; a communicator of
  // several ranks gives the leader on rank 0 and a follower elsewhere (serve_simulations).
  // Throws std::invalid_argument if the box is too small for the ranks (with the minimum).
  Simulation(const State& initial, const SimulationParams& params, std::shared_ptr<Comm> comm);
  ~Simulation();
  Simulation(Simulation&&) noexcept;
  Simulation& operator=(Simulation&&) noexcept;

  // Recomputes forces and torques from the current positions and velocities without
  // advancing the tangential springs (LAMMPS "setup" semantics).
  void evaluate_forces();

  void step();
  void advance(std::uint64_t steps);
  // Benchmarks: accumulate stats().phase_seconds (a clock read per phase and step; the
  // arithmetic is the same either way).
  void time_phases(bool on);

  std::uint64_t step_count() const;
  const SimulationParams& params() const;

  // Changes gravity (tilting the chute after settling). Other parameters may change at a
  // fork through set_params; particle counts and the box never do.
  void set_params(const SimulationParams& params);

  // Canonical copy of the full state (sorted by id).
  State state() const;
  // The particles in the engine's memory order: cheap read access for observables.
  const Particles& particles() const;
  const Box& box() const;

  // Translational + rotational kinetic energy of the mobile particles, summed in id order.
  double kinetic_energy() const;

  // The sums registered under `name` (core/owned_sums.hpp) over the whole pile: each rank
  // sums the particles it owns and the ranks' sums are added exactly, so no state is
  // gathered and the bits are those of one process, for any ranks. Collective, like state();
  // the total on every rank. std::invalid_argument if no rank knows `name`.
  std::vector<ExactSum> owned_sums(const std::string& name, const std::string& args = {}) const;
  // The kinetic energy from those sums (translational plus rotational, each summed exactly):
  // no gather, for progress lines and output.summation = "exact". Its last bits may differ
  // from kinetic_energy()'s id-order sum.
  double kinetic_energy_exact() const;

  // The number of particles of the whole pile, on every rank, without communication (a
  // progress line's count: particles().size() would gather the whole state for it).
  std::size_t particle_count() const;

  // core::first_unsound_particle over the whole pile, with no state gathered: each rank
  // checks the particles it owns and the smallest id wins (an integer max over ranks), so
  // the answer is the check of state().particles. Collective, like state(); the problem's
  // text only on the leader.
  std::optional<ParticleProblem> first_unsound_particle() const;

  const SimulationStats& stats() const;

  // Ranks the domain is decomposed over (1 for a single process).
  int ranks() const;

  // What the ranks have moved through the communicator so far (Comm::counters) and the
  // particles they own and hold as ghosts now, summed over all ranks (exact integer sums;
  // collective, like state()). For benchmarks and the README's halo figures.
  struct RankTotals {
    std::uint64_t exchange_bytes = 0, exchanges = 0, gather_bytes = 0, broadcast_bytes = 0,
                  reductions = 0, owned = 0, ghosts = 0;
    // point-to-point messages of the exchanges (CommCounters::messages), the all-to-all
    // fallbacks among them, and the time in communication (summed over ranks)
    std::uint64_t messages = 0, all_to_all = 0, comm_nanoseconds = 0;
    // the largest of any one rank: its messages, exchange bytes and time in communication
    std::uint64_t max_messages = 0, max_exchange_bytes = 0, max_comm_nanoseconds = 0;
  };
  RankTotals rank_totals() const;

  struct Impl;  // opaque (core/simulation_impl.hpp)

 private:
  void release();  // the leader's engine is gone: the followers drop theirs
  std::unique_ptr<Impl> impl_;
};

// On every rank but 0 of `comm`: follows the leader's calls until stop_simulation_service()
// on rank 0. A call that fails here before the ranks start computing (a bad message, a box
// too small) is reported to the leader, which throws naming this rank and the reason. One
// that fails while the ranks compute together (a step) is sent to every rank (Comm::fail):
// the leader's call throws PeerFailed naming this rank, the step and the reason, and this
// function throws it too; the communicator is broken and the job must be ended.
void serve_simulations(const std::shared_ptr<Comm>& comm);
// On rank 0: ends serve_simulations() on the other ranks (once, when the program is done).
void stop_simulation_service(Comm& comm);

}  // namespace chute::core
