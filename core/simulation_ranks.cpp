// The engine over several ranks: a rebuild's redistribution (cuts, migration and ghosts
// through core/rank_part.hpp) and the gathers that give the leader the single-process
// result.
#include "core/simulation_impl.hpp"

#include <algorithm>
#include <cstring>
#include <numeric>
#include <stdexcept>

#include "core/byte_pack.hpp"
#include "core/particle_fields.hpp"
#include "core/particle_records.hpp"

namespace chute::core {

std::vector<std::uint64_t> Simulation::Impl::cut_costs() const {
  std::vector<std::uint64_t> cost(n_own);
  const bool have_list = lists.has_entries_for(n_own);
  for (std::size_t k = 0; k < n_own; ++k) {
    cost[k] = p.frozen[k] ? 1 : 8;
    if (have_list && !p.frozen[k]) cost[k] += 2 * lists.entries_of(k);
  }
  return cost;
}

void Simulation::Impl::redistribute() {
  rank->balance_cuts(p, cut_costs());
  stats.neighbour_ranks = rank->peers().size();
  // the owned particles only (the ghosts are dropped), to their owners
  std::vector<std::size_t> owned(n_own);
  std::iota(owned.begin(), owned.end(), std::size_t{0});
  p.permute(owned);
  stats.migrated += rank->migrate(p, pending_pairs, pending_wall);
  p.permute(lists.spatial_order(p, box, bin_origin()));
  n_own = p.size();
  std::sort(pending_pairs.begin(), pending_pairs.end(), id_pair_less);
  std::sort(pending_wall.begin(), pending_wall.end(),
            [](const auto& a, const auto& b) { return a.id < b.id; });
  // ghosts, with the histories keyed by them (a local pair's lower id may be a ghost)
  rank->exchange_ghosts(p, n_own, params.skin, pending_pairs, pending_wall);
  std::sort(pending_pairs.begin(), pending_pairs.end(), id_pair_less);
  integrator.set_constants(p, params.dt);
  stats.ghosts = rank->ghosts();
}

std::string Simulation::Impl::local_part() const {
  State part;
  part.step = step;
  part.box = box;
  for (std::size_t k = 0; k < n_own; ++k) {
    BytePacker tmp;
    pack_particle(tmp, p, k, Record::owned);
    ByteReader rd(tmp.str());
    unpack_particle(rd, part.particles, Record::owned);
  }
  collect_histories(part.pair_history, part.wall_history);
  return pack_state(part);
}

State Simulation::Impl::gather_state() const {
  const std::vector<std::string> parts = comm->gather(local_part(), 0);
  State out;
  out.step = step;
  out.box = box;
  for (const auto& bytes : parts) {
    State s = unpack_state(bytes);
    for (std::size_t k = 0; k < s.particles.size(); ++k) {
      BytePacker tmp;
      pack_particle(tmp, s.particles, k, Record::owned);
      ByteReader rd(tmp.str());
      unpack_particle(rd, out.particles, Record::owned);
    }
    out.pair_history.insert(out.pair_history.end(), s.pair_history.begin(), s.pair_history.end());
    out.wall_history.insert(out.wall_history.end(), s.wall_history.begin(), s.wall_history.end());
  }
  out.canonicalize();
  return out;
}

double Simulation::Impl::gather_kinetic_energy() const {
  BytePacker out;
  for (std::size_t k = 0; k < n_own; ++k) {
    if (p.frozen[k]) continue;
    out.put(p.id[k]);
    out.put(energy_of(k));
  }
  const std::vector<std::string> parts = comm->gather(out.str(), 0);
  std::vector<std::pair<std::uint64_t, double>> terms;
  for (const auto& bytes : parts) {
    ByteReader rd(bytes);
    while (!rd.done()) {
      const auto id = rd.get<std::uint64_t>();
      terms.emplace_back(id, rd.get<double>());
    }
  }
  std::sort(terms.begin(), terms.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  double e = 0.0;
  for (const auto& t : terms) e += t.second;
  return e;
}

}  // namespace chute::core
