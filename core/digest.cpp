#include "core/digest.hpp"

#include "core/particle_fields.hpp"
#include "core/sha256.hpp"

#include <bit>
#include <cstring>
#include <memory>
#include <stdexcept>

namespace chute::core {

namespace {

// Feeds values to SHA-256 as fixed-width little-endian bytes, so the digest is the same on
// every platform this code builds on.
class CanonicalHasher {
 public:
  void u64(std::uint64_t v) {
    unsigned char b[8];
    for (int k = 0; k < 8; ++k) b[k] = static_cast<unsigned char>(v >> (8 * k));
    hash_.update(b, 8);
  }
  void f64(double v) { u64(std::bit_cast<std::uint64_t>(v)); }
  void vec(const Vec3& v) {
    f64(v.x());
    f64(v.y());
    f64(v.z());
  }
  // A particle field's value: Vec3 as x, y, z; integers as u64; doubles as their bits.
  void value(const Vec3& v) { vec(v); }
  void value(double v) { f64(v); }
  void value(std::uint64_t v) { u64(v); }
  Digest finish() { return hash_.finish(); }

 private:
  Sha256 hash_;
};

}  // namespace

Digest state_digest(const State& input) {
  // Hash a canonical copy only if the input is not already canonical.
  const State* s = &input;
  State sorted;
  bool canonical = true;
  for (std::size_t k = 1; k < input.particles.size() && canonical; ++k)
    canonical = input.particles.id[k - 1] < input.particles.id[k];
  if (!canonical) {
    sorted = input;
    sorted.canonicalize();
    s = &sorted;
  }
  CanonicalHasher h;
  h.u64(s->step);
  const Particles& p = s->particles;
  h.u64(p.size());
  for (std::size_t k = 0; k < p.size(); ++k) {
    // the digest's fields (core/particle_fields.hpp) in table order: id, position,
    // velocity, angular velocity, force, torque
    for_each_field_of<codec::digest>([&](const auto& f) { h.value(f.of(p)[k]); });
  }
  h.u64(s->pair_history.size());
  for (const auto& c : s->pair_history) {
    h.u64(c.id_a);
    h.u64(c.id_b);
    h.vec(c.displacement);
  }
  h.u64(s->wall_history.size());
  for (const auto& w : s->wall_history) {
    h.u64(w.id);
    h.vec(w.displacement);
  }
  return h.finish();
}

std::string to_hex(const Digest& d) {
  static const char* digits = "0123456789abcdef";
  std::string out(64, '0');
  for (std::size_t k = 0; k < d.size(); ++k) {
    out[2 * k] = digits[d[k] >> 4];
    out[2 * k + 1] = digits[d[k] & 15];
  }
  return out;
}

}  // namespace chute::core
