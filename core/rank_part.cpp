#include "core/rank_part.hpp"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>
#include <utility>

#include "core/byte_pack.hpp"
#include "core/particle_fields.hpp"
#include "core/particle_records.hpp"

namespace chute::core {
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

RankPart::RankPart(std::shared_ptr<Comm> comm, const Box& box, double largest_radius,
                   double skin)
    : comm_(std::move(comm)),
      domain_(box, comm_->size(), 2.0 * largest_radius + skin),
      largest_radius_(largest_radius) {}

void RankPart::set_skin(const Box& box, double skin) {
  domain_ = Decomposition(box, comm_->size(), 2.0 * largest_radius_ + skin);
}

void RankPart::balance_cuts(const Particles& p, const std::vector<std::uint64_t>& cost) {
  std::vector<std::uint64_t> xc(domain_.x_bins(), 0), yc(domain_.y_bins(), 0);
  for (std::size_t k = 0; k < cost.size(); ++k) {
    xc[domain_.x_bin(p.position[k].x())] += cost[k];
    yc[domain_.y_bin(p.position[k].y())] += cost[k];
  }
  comm_->sum(xc);
  comm_->sum(yc);
  domain_.balance(xc, yc);
  peers_ = domain_.neighbours(comm_->rank());
}

std::uint64_t RankPart::migrate(Particles& p, std::vector<PairHistory>& pairs,
                                std::vector<WallHistory>& walls) {
  const int me = comm_->rank(), nr = comm_->size();
  std::vector<int> slot(static_cast<std::size_t>(nr), -1);  // rank -> index in peers
  for (std::size_t i = 0; i < peers_.size(); ++i) slot[peers_[i]] = static_cast<int>(i);
  std::vector<BytePacker> out(peers_.size());
  std::vector<std::pair<int, BytePacker>> far;  // migrants to ranks that are no neighbour
  std::vector<std::size_t> stay;
  stay.reserve(p.size());
  for (std::size_t k = 0; k < p.size(); ++k) {
    const int dest = domain_.owner(p.position[k]);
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
    pack_histories(*to, p.id[k], pairs, walls);
  }
  // one sum gives the count of migrants and tells every rank whether any must skip a rank
  std::vector<std::uint64_t> moved{p.size() - stay.size(), far.empty() ? 0u : 1u};
  comm_->sum(moved);
  std::vector<std::string> arrived;  // in rank order
  if (moved[1] == 0) {
    peer_send_.resize(peers_.size());
    for (std::size_t i = 0; i < peers_.size(); ++i) peer_send_[i].swap(out[i].str());
    comm_->exchange_peers(peers_, peer_send_, peer_recv_, /*sizes_known=*/false);
    arrived.swap(peer_recv_);
  } else {
    std::vector<std::string> send(static_cast<std::size_t>(nr));
    for (std::size_t i = 0; i < peers_.size(); ++i) send[peers_[i]].swap(out[i].str());
    for (auto& [rank, packed] : far) send[rank].swap(packed.str());
    arrived = comm_->exchange(send);
  }
  p.permute(stay);
  for (const std::string& bytes : arrived) {
    ByteReader in(bytes);
    while (!in.done()) {
      unpack_particle(in, p, Record::owned);
      unpack_histories(in, pairs, walls);
    }
  }
  return moved[0];
}

void RankPart::exchange_ghosts(Particles& p, std::size_t owned, double skin,
                               std::vector<PairHistory>& pairs,
                               const std::vector<WallHistory>& walls) {
  // A particle of radius r_k is a candidate partner (distance < r_k + r_j + skin) only of
  // particles within r_k + largest_radius + skin of it, and every owned particle lies in
  // its sub-domain now: so it is a ghost only that close to another sub-domain, which is
  // then one of the neighbours (no other comes within the ghost width). At large alpha
  // that halves the halo, whose ghosts are nearly all fine (README, MPI).
  const std::size_t np = peers_.size();
  ghost_send_.assign(np, {});
  std::vector<BytePacker> gout(np);
  for (std::size_t k = 0; k < owned; ++k) {
    const double reach = p.radius[k] + largest_radius_ + skin;
    for (std::size_t i = 0; i < np; ++i) {
      if (!domain_.near(peers_[i], p.position[k], reach)) continue;
      ghost_send_[i].push_back(static_cast<std::uint32_t>(k));
      pack_particle(gout[i], p, k, Record::ghost);
      pack_histories(gout[i], p.id[k], pairs, walls);
    }
  }
  peer_send_.resize(np);
  for (std::size_t i = 0; i < np; ++i) peer_send_[i].swap(gout[i].str());
  comm_->exchange_peers(peers_, peer_send_, peer_recv_, /*sizes_known=*/false);
  std::vector<WallHistory> ghost_walls;  // never used: walls act on owned particles only
  ghosts_from_.assign(np, 0);
  for (std::size_t i = 0; i < np; ++i) {
    const std::size_t before = p.size();
    ByteReader in(peer_recv_[i]);
    while (!in.done()) {
      unpack_particle(in, p, Record::ghost);
      unpack_histories(in, pairs, ghost_walls);
    }
    ghosts_from_[i] = p.size() - before;
  }
  ghosts_ = p.size() - owned;
}

BinOrigin RankPart::bin_origin(const Box& box) const {
  BinOrigin o;
  const int r = comm_->rank();
  // a little more than the ghost width: every ghost lies within it of the sub-domain
  const double before = domain_.ghost_width() * (1.0 + 1e-6) + 1e-6;
  auto start = [&](double cut, double length) {
    double v = cut - before;
    while (v < 0.0) v += length;
    return v < length ? v : 0.0;
  };
  if (domain_.px() > 1) {
    o.x = true;
    o.x0 = start(domain_.x_cuts()[r % domain_.px()], box.lx);
  }
  if (domain_.py() > 1) {
    o.y = true;
    o.y0 = start(domain_.y_cuts()[r / domain_.px()], box.ly);
  }
  return o;
}

void RankPart::begin_ghost_update(const Particles& p) {
  const std::size_t np = peers_.size();
  peer_send_.resize(np);
  peer_recv_.resize(np);
  for (std::size_t i = 0; i < np; ++i) {
    peer_send_[i].resize(kUpdateBytes * ghost_send_[i].size());
    char* at = peer_send_[i].data();
    for (std::uint32_t k : ghost_send_[i]) {
      for_each_field_of<codec::ghost_update>([&](const auto& f) { at = put_vec(at, f.of(p)[k]); });
    }
    peer_recv_[i].resize(kUpdateBytes * ghosts_from_[i]);
  }
  comm_->begin_exchange_peers(peers_, peer_send_, peer_recv_);
}

void RankPart::finish_ghost_update(Particles& p, std::size_t owned) {
  comm_->finish_exchange_peers();
  std::size_t g = owned;
  for (std::size_t i = 0; i < peers_.size(); ++i) {
    const char* at = peer_recv_[i].data();
    for (std::size_t c = 0; c < ghosts_from_[i]; ++c, ++g) {
      for_each_field_of<codec::ghost_update>([&](const auto& f) { at = get_vec(at, f.of(p)[g]); });
    }
  }
  if (g != p.size()) throw std::runtime_error("ghost updates do not match the ghosts");
}

}  // namespace chute::core
