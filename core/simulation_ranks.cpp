// The engine over several ranks: the cuts between sub-domains, particles moving to their
// owners, the ghosts, and the gathers that give the leader the single-process result.
#include "core/simulation_impl.hpp"

#include <algorithm>
#include <numeric>
#include <stdexcept>

#include "core/byte_pack.hpp"
#include "core/particle_records.hpp"

namespace chute::core {

void Simulation::Impl::keep_first(std::size_t n) {
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  p.permute(order);
}

void Simulation::Impl::balance_cuts() {
  std::vector<std::uint64_t> xc(domain->x_bins(), 0), yc(domain->y_bins(), 0);
  const bool have_list = list_valid && gather_start.size() > n_own;
  for (std::size_t k = 0; k < n_own; ++k) {
    std::uint64_t c = p.frozen[k] ? 1 : 8;
    if (have_list && !p.frozen[k]) c += 2 * (gather_start[k + 1] - gather_start[k]);
    xc[domain->x_bin(p.position[k].x())] += c;
    yc[domain->y_bin(p.position[k].y())] += c;
  }
  comm->sum(xc);
  comm->sum(yc);
  domain->balance(xc, yc);
}

void Simulation::Impl::redistribute() {
  keep_first(n_own);
  balance_cuts();
  const int me = comm->rank(), nr = comm->size();
  std::vector<BytePacker> out(nr);
  std::vector<std::size_t> stay;
  stay.reserve(n_own);
  for (std::size_t k = 0; k < n_own; ++k) {
    const int dest = domain->owner(p.position[k]);
    if (dest == me) {
      stay.push_back(k);
      continue;
    }
    pack_particle(out[dest], p, k, Record::owned);
    pack_histories(out[dest], p.id[k], pending_pairs, pending_wall);
  }
  std::vector<std::uint64_t> moved{n_own - stay.size()};
  comm->sum(moved);
  stats.migrated += moved[0];
  std::vector<std::string> send(nr);
  for (int r = 0; r < nr; ++r) send[r] = std::move(out[r].str());
  const std::vector<std::string> arrived = comm->exchange(send);
  p.permute(stay);
  for (int r = 0; r < nr; ++r) {
    ByteReader in(arrived[r]);
    while (!in.done()) {
      unpack_particle(in, p, Record::owned);
      unpack_histories(in, pending_pairs, pending_wall);
    }
  }
  p.permute(neighbors.spatial_order(p, box));
  n_own = p.size();
  std::sort(pending_pairs.begin(), pending_pairs.end(), id_pair_less);
  std::sort(pending_wall.begin(), pending_wall.end(),
            [](const auto& a, const auto& b) { return a.id < b.id; });

  // ghosts, with the histories keyed by them (a local pair's lower id may be a ghost).
  // A particle of radius r_k is a candidate partner (distance < r_k + r_j + skin) only of
  // particles within r_k + largest_radius + skin of it, and every owned particle lies in
  // its sub-domain now: so it is a ghost only that close to another sub-domain. At large
  // alpha that halves the halo, whose ghosts are nearly all fine (README, MPI).
  ghost_send.assign(nr, {});
  std::vector<BytePacker> gout(nr);
  for (std::size_t k = 0; k < n_own; ++k) {
    const double reach = p.radius[k] + largest_radius + params.skin;
    for (int r = 0; r < nr; ++r) {
      if (r == me || !domain->near(r, p.position[k], reach)) continue;
      ghost_send[r].push_back(static_cast<std::uint32_t>(k));
      pack_particle(gout[r], p, k, Record::ghost);
      pack_histories(gout[r], p.id[k], pending_pairs, pending_wall);
    }
  }
  for (int r = 0; r < nr; ++r) send[r] = std::move(gout[r].str());
  const std::vector<std::string> ghosts = comm->exchange(send);
  std::vector<WallHistory> ghost_walls;  // never used: walls act on owned particles only
  for (int r = 0; r < nr; ++r) {
    ByteReader in(ghosts[r]);
    while (!in.done()) {
      unpack_particle(in, p, Record::ghost);
      unpack_histories(in, pending_pairs, ghost_walls);
    }
  }
  std::sort(pending_pairs.begin(), pending_pairs.end(), id_pair_less);
  integration_constants();
  stats.ghosts = p.size() - n_own;
}

void Simulation::Impl::update_ghosts() {
  const int nr = comm->size();
  std::vector<std::string> send(nr);
  for (int r = 0; r < nr; ++r) {
    BytePacker out;
    for (std::uint32_t k : ghost_send[r]) {
      out.put(p.position[k]);
      out.put(p.velocity[k]);
      out.put(p.angular_velocity[k]);
    }
    send[r] = std::move(out.str());
  }
  const std::vector<std::string> in = comm->exchange(send);
  std::size_t g = n_own;
  for (int r = 0; r < nr; ++r) {
    ByteReader rd(in[r]);
    while (!rd.done()) {
      if (g >= p.size()) throw std::runtime_error("more ghost updates than ghosts");
      p.position[g] = rd.vec();
      p.velocity[g] = rd.vec();
      p.angular_velocity[g] = rd.vec();
      ++g;
    }
  }
  if (g != p.size()) throw std::runtime_error("fewer ghost updates than ghosts");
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
