// The force computation: the pair phase over the inner list (core/pair_phase.hpp, the list
// from core/simulation_lists.cpp) and the gather that sums each particle's contacts in a
// fixed order.
#include "core/simulation_impl.hpp"

namespace chute::core {

void Simulation::Impl::evaluate_pairs(bool setup, bool halo_in_flight) {
  const PairList list = lists.pair_view();
  HaloInFlight halo;
  if (halo_in_flight) {
    halo.progress = [this] { rank->progress_ghost_update(); };
    halo.finish = [this] { finish_ghost_update(); };
  }
  const PairPhase::Outcome out = pair_phase.evaluate(list, p, box, coef, params.pair_kernel,
                                                     setup, halo_in_flight ? &halo : nullptr);
  stats.touching_pairs = out.touching;
  stats.batched_pairs = out.batched;
  mark_stale_entries();
}

void Simulation::Impl::mark_stale_entries() {
  pair_phase.for_each_changed([&](std::uint32_t k) { lists.mark_changed(k); });
}

void Simulation::Impl::gather_forces(bool setup) {
  const PairLists::GatherView l = lists.gather_view();
  const ContactGather g{.a = integrator.arrays(p),
                        .start = l.start,
                        .entries = l.entries,
                        .touching_entries = l.touching_entries,
                        .count = l.count,
                        .stale = l.stale,
                        .touching = l.touching,
                        .slot = l.slot,
                        .wall_spring = wall_history.data(),
                        .wall_on = wall_touching.data(),
                        .coef = coef,
                        .has_wall = params.wall_z.has_value(),
                        .wall_z = params.wall_z.value_or(0.0),
                        .gx = params.gravity.x(),
                        .gy = params.gravity.y(),
                        .gz = params.gravity.z(),
                        .setup = setup};
  const bool parallel = gather_split.size() > kParallelMin;
  gather_split.prepare(parallel ? omp_get_max_threads() : 1);
#pragma omp parallel if (parallel)
  {
    const ThreadTimer timer(gather_split);
    const auto [first, last] = gather_split.range(omp_get_thread_num(), omp_get_num_threads());
    gather_contacts(g, first, last);
  }
  gather_split.learn();
}

void Simulation::Impl::compute_forces(bool setup, bool moved, PhaseClock& clock) {
  const ListUpdate update = list_update(moved);
  // Over ranks on an unchanged list, the ghost update travels while the interior pairs
  // are evaluated (its wait then counts in the pair phase's time); a list built anew needs
  // the ghosts' positions first.
  const bool overlap = halo_overlap && distributed() && update == ListUpdate::none;
  stats.overlapped_updates += overlap;
  if (update == ListUpdate::outer) {
    rebuild();
  } else if (overlap) {
    begin_ghost_update();
  } else {
    if (distributed()) update_ghosts();
    if (update == ListUpdate::inner) build_inner();
  }
  clock.lap(&SimulationStats::PhaseSeconds::neighbor);
  evaluate_pairs(setup, overlap);
  clock.lap(&SimulationStats::PhaseSeconds::pairs);
  gather_forces(setup);
  clock.lap(&SimulationStats::PhaseSeconds::gather);
}

}  // namespace chute::core
