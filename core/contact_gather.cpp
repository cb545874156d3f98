// The gather of core/contact_gather.hpp for the baseline target, and the choice between it
// and the AVX2 build (core/contact_gather_avx2.cpp) at run time.
#include "core/contact_gather.hpp"

#include <cstring>

#include "core/contact_batch.hpp"

namespace chute::core {

namespace generic {

namespace {
// Two doubles in one register. Each lane's add, multiply and subtract is the scalar one,
// so a sum taken two components at a time has the scalar sums' bits.
using Pair2 = double __attribute__((vector_size(16)));
Pair2 load_pair(const double* p) {
  Pair2 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
}  // namespace

void gather_contacts(const ContactGather& g, std::size_t first, std::size_t last) {
  // local copies: kept in registers, never reloaded after a store
  const ParticleArrays a = g.a;
  const std::uint32_t* start = g.start;
  const GatherEntry* entry = g.touching_entries;
  const std::uint32_t* count = g.count;
  const std::uint8_t* stale = g.stale;
  const ContactResult* slot = g.slot;
  const bool has_wall = g.has_wall;
  const double gx = g.gx, gy = g.gy, gz = g.gz;
  for (std::size_t k = first; k < last; ++k) {
    if (a.frozen[k]) {
      a.f[k].setZero();
      a.t[k].setZero();
      continue;
    }
    if (stale[k]) g.refill(k);
    // x and y of each sum side by side in one register (Pair2), z alone.
    Pair2 fxy = {0.0, 0.0}, txy = {0.0, 0.0};
    double fz = 0.0, tz = 0.0;
    const double rk = a.radius[k];
    // The contact's force times `side`; its torque on k acts at the contact point,
    // rk - overlap/2 from its centre.
    auto add = [&](const ContactResult& c, double side) {
      fxy += side * load_pair(c.f);
      fz += side * c.f[2];
      const double arm = rk - c.half_overlap;
      txy -= arm * load_pair(c.tor);
      tz -= arm * c.tor[2];
    };
    const GatherEntry* e = entry + start[k];
    for (const GatherEntry* end = e + count[k]; e != end; ++e) add(slot[e->slot], kEntrySide[e->is_j]);
    ContactResult wall;
    if (has_wall && g.wall_contact(k, wall)) add(wall, 1.0);
    const double m = a.mass[k];
    a.f[k] = Vec3(fxy[0] + m * gx, fxy[1] + m * gy, fz + m * gz);
    a.t[k] = Vec3(txy[0], txy[1], tz);
  }
}

}  // namespace generic

#if !defined(CHUTE_BATCH_AVX2)
namespace avx2 {
void gather_contacts(const ContactGather& g, std::size_t first, std::size_t last) {
  generic::gather_contacts(g, first, last);
}
}  // namespace avx2
#endif

void gather_contacts(const ContactGather& g, std::size_t first, std::size_t last) {
  static const bool wide = batch_has_avx2();
  wide ? avx2::gather_contacts(g, first, last) : generic::gather_contacts(g, first, last);
}

}  // namespace chute::core
