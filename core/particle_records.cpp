#include "core/particle_records.hpp"

#include <algorithm>
#include <type_traits>

#include "core/particle_fields.hpp"

namespace chute::core {

namespace {

// A ghost's record at a rebuild, or a migrant's: the fields each carries
// (core/particle_fields.hpp), in table order, as their exact bytes.
template <unsigned C>
void pack_fields(BytePacker& out, const Particles& p, std::size_t k) {
  for_each_field_of<C>([&](const auto& f) { out.put(f.of(p)[k]); });
}

// Every array grows by one: the value read where the record carries the field, else zero.
template <unsigned C>
void unpack_fields(ByteReader& in, Particles& p) {
  for_each_field([&](const auto& f) {
    using T = typename std::remove_cvref_t<decltype(f)>::value_type;
    if constexpr (std::is_same_v<T, Vec3>) {
      f.of(p).push_back(f.carried_by(C) ? in.vec() : zero_of(f));
    } else {
      f.of(p).push_back(f.carried_by(C) ? in.get<T>() : zero_of(f));
    }
  });
}

}  // namespace

void pack_particle(BytePacker& out, const Particles& p, std::size_t k, Record what) {
  if (what == Record::ghost) {
    pack_fields<codec::ghost_record>(out, p, k);
  } else {
    pack_fields<codec::migrant>(out, p, k);
  }
}

void unpack_particle(ByteReader& in, Particles& p, Record what) {
  if (what == Record::ghost) {
    unpack_fields<codec::ghost_record>(in, p);
  } else {
    unpack_fields<codec::migrant>(in, p);
  }
}

void pack_histories(BytePacker& out, std::uint64_t id, const std::vector<PairHistory>& pairs,
                    const std::vector<WallHistory>& walls) {
  auto first = std::lower_bound(pairs.begin(), pairs.end(), id,
                                [](const PairHistory& h, std::uint64_t v) { return h.id_a < v; });
  auto last = first;
  while (last != pairs.end() && last->id_a == id) ++last;
  out.put<std::uint32_t>(static_cast<std::uint32_t>(last - first));
  for (auto it = first; it != last; ++it) {
    out.put(it->id_b);
    out.put(it->displacement);
  }
  auto w = std::lower_bound(walls.begin(), walls.end(), id,
                            [](const WallHistory& h, std::uint64_t v) { return h.id < v; });
  const bool has_wall = w != walls.end() && w->id == id;
  out.put<std::uint8_t>(has_wall ? 1 : 0);
  out.put<std::uint64_t>(id);
  if (has_wall) out.put(w->displacement);
}

void unpack_histories(ByteReader& in, std::vector<PairHistory>& pairs,
                      std::vector<WallHistory>& walls) {
  const auto n = in.get<std::uint32_t>();
  std::vector<PairHistory> mine(n);
  for (auto& h : mine) {
    h.id_b = in.get<std::uint64_t>();
    h.displacement = in.vec();
  }
  const auto has_wall = in.get<std::uint8_t>();
  const auto id = in.get<std::uint64_t>();
  for (auto& h : mine) {
    h.id_a = id;
    pairs.push_back(h);
  }
  if (has_wall) walls.push_back({id, in.vec()});
}

std::string pack_state(const State& s) {
  BytePacker out;
  out.put(s.step);
  out.put(s.box.lx);
  out.put(s.box.ly);
  out.put<std::uint64_t>(s.particles.size());
  for (std::size_t k = 0; k < s.particles.size(); ++k)
    pack_particle(out, s.particles, k, Record::owned);
  out.put<std::uint64_t>(s.pair_history.size());
  for (const auto& h : s.pair_history) {
    out.put(h.id_a);
    out.put(h.id_b);
    out.put(h.displacement);
  }
  out.put<std::uint64_t>(s.wall_history.size());
  for (const auto& h : s.wall_history) {
    out.put(h.id);
    out.put(h.displacement);
  }
  return std::move(out.str());
}

State unpack_state(const std::string& bytes) {
  ByteReader in(bytes);
  State s;
  s.step = in.get<std::uint64_t>();
  s.box.lx = in.get<double>();
  s.box.ly = in.get<double>();
  const auto n = in.get<std::uint64_t>();
  s.particles.reserve(n);
  for (std::uint64_t k = 0; k < n; ++k) unpack_particle(in, s.particles, Record::owned);
  s.pair_history.resize(in.get<std::uint64_t>());
  for (auto& h : s.pair_history) {
    h.id_a = in.get<std::uint64_t>();
    h.id_b = in.get<std::uint64_t>();
    h.displacement = in.vec();
  }
  s.wall_history.resize(in.get<std::uint64_t>());
  for (auto& h : s.wall_history) {
    h.id = in.get<std::uint64_t>();
    h.displacement = in.vec();
  }
  if (!in.done()) throw std::runtime_error("trailing bytes after a state sent between ranks");
  return s;
}

std::string pack_params(const SimulationParams& sp) {
  BytePacker out;
  out.put(sp.contact.k_n);
  out.put(sp.contact.restitution);
  out.put(sp.contact.friction);
  out.put(sp.contact.k_t_ratio);
  out.put(sp.contact.tangential_damping);
  out.put(sp.gravity);
  out.put(sp.dt);
  out.put(sp.skin);
  out.put<std::uint8_t>(sp.wall_z ? 1 : 0);
  out.put(sp.wall_z.value_or(0.0));
  out.put(static_cast<std::uint8_t>(sp.pair_kernel));
  out.put<std::uint8_t>(sp.adapt_skin ? 1 : 0);
  return std::move(out.str());
}

SimulationParams unpack_params(ByteReader& in) {
  SimulationParams sp;
  sp.contact.k_n = in.get<double>();
  sp.contact.restitution = in.get<double>();
  sp.contact.friction = in.get<double>();
  sp.contact.k_t_ratio = in.get<double>();
  sp.contact.tangential_damping = in.get<double>();
  sp.gravity = in.vec();
  sp.dt = in.get<double>();
  sp.skin = in.get<double>();
  const bool has_wall = in.get<std::uint8_t>() != 0;
  const double wall = in.get<double>();
  if (has_wall) sp.wall_z = wall;
  sp.pair_kernel = static_cast<PairKernel>(in.get<std::uint8_t>());
  sp.adapt_skin = in.get<std::uint8_t>() != 0;
  return sp;
}

}  // namespace chute::core
