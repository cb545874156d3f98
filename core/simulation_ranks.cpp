// The engine over several ranks: the cuts between sub-domains, particles moving to their
// owners, the ghosts, and the gathers that give the leader the single-process result.
#include "core/simulation_impl.hpp"

#include <algorithm>
#include <cstring>
#include <numeric>
#include <stdexcept>

#include "core/byte_pack.hpp"
#include "core/particle_fields.hpp"
#include "core/particle_records.hpp"

namespace chute::core {

void Simulation::Impl::keep_first(std::size_t n) {
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  p.permute(order);
}

void Simulation::Impl::balance_cuts() {
  std::vector<std::uint64_t> xc(domain->x_bins(), 0), yc(domain->y_bins(), 0);
  const bool have_list = lists.has_entries_for(n_own);
  for (std::size_t k = 0; k < n_own; ++k) {
    std::uint64_t c = p.frozen[k] ? 1 : 8;
    if (have_list && !p.frozen[k]) c += 2 * lists.entries_of(k);
    xc[domain->x_bin(p.position[k].x())] += c;
    yc[domain->y_bin(p.position[k].y())] += c;
  }
  comm->sum(xc);
  comm->sum(yc);
  domain->balance(xc, yc);
}

void Simulation::Impl::migrate() {
  const int me = comm->rank(), nr = comm->size();
  std::vector<int> slot(static_cast<std::size_t>(nr), -1);  // rank -> index in peers
  for (std::size_t i = 0; i < peers.size(); ++i) slot[peers[i]] = static_cast<int>(i);
  std::vector<BytePacker> out(peers.size());
  std::vector<std::pair<int, BytePacker>> far;  // migrants to ranks that are no neighbour
  std::vector<std::size_t> stay;
  stay.reserve(n_own);
  for (std::size_t k = 0; k < n_own; ++k) {
    const int dest = domain->owner(p.position[k]);
    if (dest == me) {
      stay.push_back(k);
      continue;
    }
    BytePacker* to = nullptr;
    if (slot[dest] >= 0) {
      to = &out[slot[dest]];
    } else {
      auto it = std::find_if(far.begin(), far.end(), [&](const auto& f) { return f.first == dest; });
      if (it == far.end()) it = far.insert(far.end(), {dest, BytePacker{}});
      to = &it->second;
    }
    pack_particle(*to, p, k, Record::owned);
    pack_histories(*to, p.id[k], pending_pairs, pending_wall);
  }
  // one sum gives the count of migrants and tells every rank whether any must skip a rank
  std::vector<std::uint64_t> moved{n_own - stay.size(), far.empty() ? 0u : 1u};
  comm->sum(moved);
  stats.migrated += moved[0];
  std::vector<std::string> arrived;  // in rank order
  if (moved[1] == 0) {
    peer_send.resize(peers.size());
    for (std::size_t i = 0; i < peers.size(); ++i) peer_send[i].swap(out[i].str());
    comm->exchange_peers(peers, peer_send, peer_recv, /*sizes_known=*/false);
    arrived.swap(peer_recv);
  } else {
    std::vector<std::string> send(static_cast<std::size_t>(nr));
    for (std::size_t i = 0; i < peers.size(); ++i) send[peers[i]].swap(out[i].str());
    for (auto& [rank, packed] : far) send[rank].swap(packed.str());
    arrived = comm->exchange(send);
  }
  p.permute(stay);
  for (const std::string& bytes : arrived) {
    ByteReader in(bytes);
    while (!in.done()) {
      unpack_particle(in, p, Record::owned);
      unpack_histories(in, pending_pairs, pending_wall);
    }
  }
}

void Simulation::Impl::redistribute() {
  keep_first(n_own);
  balance_cuts();
  peers = domain->neighbours(comm->rank());
  stats.neighbour_ranks = peers.size();
  migrate();
  p.permute(lists.spatial_order(p, box, bin_origin()));
  n_own = p.size();
  std::sort(pending_pairs.begin(), pending_pairs.end(), id_pair_less);
  std::sort(pending_wall.begin(), pending_wall.end(),
            [](const auto& a, const auto& b) { return a.id < b.id; });

  // ghosts, with the histories keyed by them (a local pair's lower id may be a ghost).
  // A particle of radius r_k is a candidate partner (distance < r_k + r_j + skin) only of
  // particles within r_k + largest_radius + skin of it, and every owned particle lies in
  // its sub-domain now: so it is a ghost only that close to another sub-domain, which is
  // then one of the neighbours (no other comes within the ghost width). At large alpha
  // that halves the halo, whose ghosts are nearly all fine (README, MPI).
  const std::size_t np = peers.size();
  ghost_send.assign(np, {});
  std::vector<BytePacker> gout(np);
  for (std::size_t k = 0; k < n_own; ++k) {
    const double reach = p.radius[k] + largest_radius + params.skin;
    for (std::size_t i = 0; i < np; ++i) {
      if (!domain->near(peers[i], p.position[k], reach)) continue;
      ghost_send[i].push_back(static_cast<std::uint32_t>(k));
      pack_particle(gout[i], p, k, Record::ghost);
      pack_histories(gout[i], p.id[k], pending_pairs, pending_wall);
    }
  }
  peer_send.resize(np);
  for (std::size_t i = 0; i < np; ++i) peer_send[i].swap(gout[i].str());
  comm->exchange_peers(peers, peer_send, peer_recv, /*sizes_known=*/false);
  std::vector<WallHistory> ghost_walls;  // never used: walls act on owned particles only
  ghosts_from.assign(np, 0);
  for (std::size_t i = 0; i < np; ++i) {
    const std::size_t before = p.size();
    ByteReader in(peer_recv[i]);
    while (!in.done()) {
      unpack_particle(in, p, Record::ghost);
      unpack_histories(in, pending_pairs, ghost_walls);
    }
    ghosts_from[i] = p.size() - before;
  }
  std::sort(pending_pairs.begin(), pending_pairs.end(), id_pair_less);
  integrator.set_constants(p, params.dt);
  stats.ghosts = p.size() - n_own;
}

BinOrigin Simulation::Impl::bin_origin() const {
  BinOrigin o;
  if (!distributed()) return o;
  const int r = comm->rank();
  // a little more than the ghost width: every ghost lies within it of the sub-domain
  const double before = domain->ghost_width() * (1.0 + 1e-6) + 1e-6;
  auto start = [&](double cut, double length) {
    double v = cut - before;
    while (v < 0.0) v += length;
    return v < length ? v : 0.0;
  };
  if (domain->px() > 1) {
    o.x = true;
    o.x0 = start(domain->x_cuts()[r % domain->px()], box.lx);
  }
  if (domain->py() > 1) {
    o.y = true;
    o.y0 = start(domain->y_cuts()[r / domain->px()], box.ly);
  }
  return o;
}

namespace {

// A ghost update's record: the fields of codec::ghost_update (position, velocity and
// spin, core/particle_fields.hpp), 9 doubles as their exact bytes.
constexpr std::size_t kUpdateBytes = record_bytes_of<codec::ghost_update>();
static_assert(kUpdateBytes == 9 * sizeof(double));

char* put_vec(char* at, const Vec3& v) {
  const double xyz[3] = {v.x(), v.y(), v.z()};
  std::memcpy(at, xyz, sizeof xyz);
  return at + sizeof xyz;
}

const char* get_vec(const char* at, Vec3& v) {
  double xyz[3];
  std::memcpy(xyz, at, sizeof xyz);
  v = Vec3(xyz[0], xyz[1], xyz[2]);
  return at + sizeof xyz;
}

}  // namespace

void Simulation::Impl::begin_ghost_update() {
  // Written into the buffers of the last exchange: after the first step following a
  // rebuild, a step allocates nothing here.
  const std::size_t np = peers.size();
  peer_send.resize(np);
  peer_recv.resize(np);
  for (std::size_t i = 0; i < np; ++i) {
    peer_send[i].resize(kUpdateBytes * ghost_send[i].size());
    char* at = peer_send[i].data();
    for (std::uint32_t k : ghost_send[i]) {
      for_each_field_of<codec::ghost_update>([&](const auto& f) { at = put_vec(at, f.of(p)[k]); });
    }
    peer_recv[i].resize(kUpdateBytes * ghosts_from[i]);
  }
  comm->begin_exchange_peers(peers, peer_send, peer_recv);
}

void Simulation::Impl::finish_ghost_update() {
  comm->finish_exchange_peers();
  const std::size_t np = peers.size();
  std::size_t g = n_own;
  for (std::size_t i = 0; i < np; ++i) {
    const char* at = peer_recv[i].data();
    for (std::size_t c = 0; c < ghosts_from[i]; ++c, ++g) {
      for_each_field_of<codec::ghost_update>([&](const auto& f) { at = get_vec(at, f.of(p)[g]); });
    }
  }
  if (g != p.size()) throw std::runtime_error("ghost updates do not match the ghosts");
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
