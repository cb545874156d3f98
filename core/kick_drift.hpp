// The first half of a velocity-Verlet step over a range of particles: half a kick, the
// drift, the periodic wrap and the neighbour list's rebuild check, in one pass (LAMMPS fix
// nve/sphere initial_integrate, then the wrap that keeps positions in their canonical
// image). It can first give the previous step's closing half kick (LAMMPS
// final_integrate), which the engine defers to here within a run of steps: both kicks use
// the same force, so one pass over the velocities does both, each rounded as before.
//
// Built for the baseline target and, on x86-64, for AVX2 with the same bits: the AVX2
// build moves four particles per group, their twelve coordinates as three vectors, with
// each lane's product and sum the scalar one. A group with a frozen particle, a particle
// that crosses a periodic face, or one that may have moved past half the skin takes the
// scalar path, particle by particle, so the wrap and the rebuild decision are the scalar
// ones. The CPU picks at run time, as for the contact law (core/contact_batch.hpp).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/neighbor_list.hpp"
#include "core/state.hpp"

namespace chute::core {

// The particle arrays the integrator and the gather use, as raw pointers, with the half
// kick on them. Made per thread inside each parallel region: Eigen's vector stores are
// declared to alias anything, so arrays reached through the engine's members would be
// reloaded after every store, while these local pointers stay in registers.
struct ParticleArrays {
  const std::uint8_t* frozen;
  const double* radius;
  const double* mass;
  const double* dtf_over_m;      // dt/2 / m
  const double* dtf_rot_over_i;  // dt/2 / I
  Vec3* x;
  Vec3* v;
  Vec3* w;
  Vec3* f;
  Vec3* t;
  std::int32_t* image_x;
  std::int32_t* image_y;
  ParticleArrays(Particles& p, const std::vector<double>& dtf_m, const std::vector<double>& dtf_i)
      : frozen(p.frozen.data()), radius(p.radius.data()), mass(p.mass.data()),
        dtf_over_m(dtf_m.data()), dtf_rot_over_i(dtf_i.data()), x(p.position.data()),
        v(p.velocity.data()), w(p.angular_velocity.data()), f(p.force.data()),
        t(p.torque.data()), image_x(p.image_x.data()), image_y(p.image_y.data()) {}

  // Half a step of force on particle k's velocity, and of torque on its spin (the
  // expressions of LAMMPS fix nve/sphere).
  // (Component by component: Eigen's whole-vector copies went through the stack.)
  void kick_velocity(std::size_t k) const { kick(v[k].data(), dtf_over_m[k], f[k].data()); }
  void kick_spin(std::size_t k) const { kick(w[k].data(), dtf_rot_over_i[k], t[k].data()); }
  static void kick(double* u, double a, const double* g) {
    u[0] = u[0] + a * g[0];
    u[1] = u[1] + a * g[1];
    u[2] = u[2] + a * g[2];
  }
};

// Whether a particle at x has moved more than skin/2 from `built`, where the last rebuild
// saw it: then the list may miss a pair. Made once per loop, like PeriodicSeparation.
struct SkinCheck {
  PeriodicSeparation displacement;
  double limit;  // (skin/2)^2
  SkinCheck(const Box& box, double skin) : displacement(box), limit(0.25 * skin * skin) {}
  bool moved_past(const Vec3& x, const Vec3& built) const {
    double d[3];
    return displacement(x, built, d) > limit;
  }
};

static_assert(sizeof(Vec3) == 3 * sizeof(double), "the AVX2 build reads Vec3 arrays as doubles");

struct KickDrift {
  ParticleArrays a;
  bool closing;        // first the previous step's closing half kick
  double dt;
  double lx, ly;       // the periodic box
  const Vec3* built;   // positions at the last rebuild; nullptr: no list, no check
  SkinCheck skin;

  // Particle k's kick(s), drift and wrap; returns whether it moved past half the skin.
  bool one(std::size_t k) const {
    if (a.frozen[k]) return false;
    if (closing) a.kick_velocity(k);
    a.kick_velocity(k);
    const double* v = a.v[k].data();
    double* x = a.x[k].data();
    double px = x[0] + dt * v[0], py = x[1] + dt * v[1];
    const double pz = x[2] + dt * v[2];
    wrap_once(px, lx, a.image_x[k]);
    wrap_once(py, ly, a.image_y[k]);
    x[0] = px, x[1] = py, x[2] = pz;
    if (closing) a.kick_spin(k);
    a.kick_spin(k);
    return built && skin.moved_past(Vec3(px, py, pz), built[k]);
  }
};

// Particles [first, last); returns whether any moved past half the skin.
bool kick_drift(const KickDrift& s, std::size_t first, std::size_t last);
// The closing half kick alone on particles [first, last) (frozen ones stay).
void closing_kick(const ParticleArrays& a, std::size_t first, std::size_t last);

// The builds themselves, for the tests that compare them.
namespace generic {
bool kick_drift(const KickDrift& s, std::size_t first, std::size_t last);
void closing_kick(const ParticleArrays& a, std::size_t first, std::size_t last);
}  // namespace generic
namespace avx2 {  // call only where batch_has_avx2()
bool kick_drift(const KickDrift& s, std::size_t first, std::size_t last);
void closing_kick(const ParticleArrays& a, std::size_t first, std::size_t last);
}  // namespace avx2

}  // namespace chute::core
