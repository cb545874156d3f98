// The contact kernel itself (core/contact_kernel.hpp), one branch at a time, against values
// worked out by hand from the formulas. The geometry is chosen so that most inputs and
// results are exact in binary (overlap 1/4, normal along x), which lets the normal part be
// compared with ==; the tangential results involve square roots and are compared to 1e-14.
//
// It guards the kernel's arithmetic while the engine around it is optimised: every branch
// the engine can take is reached here, including k_t = 0, which no simulation test reaches.
#include <catch2/catch.hpp>
#include <cmath>

#include "core/contact_kernel.hpp"

using chute::core::ContactCoefficients;
using chute::core::ContactResult;
using chute::core::evaluate_contact;

namespace {

// k_n 1000, k_t 100, mu 0.5, no tangential dashpot, dt 1/8; beta is unused by the kernel
// (the caller passes eta_n).
ContactCoefficients coefficients() {
  return {1000.0, 100.0, 0.5, 0.0, 0.0, 0.125};
}

// Particle i at +x of j: d = (3/4, 0, 0), radii summing to 1, so delta = 1/4, n = (1, 0, 0).
struct Pair {
  double d[3] = {0.75, 0.0, 0.0};
  double rsq = 0.5625;
  double radsum = 1.0;
  double vr[3] = {0.0, 0.0, 0.0};
  double wr[3] = {0.0, 0.0, 0.0};
  double eta_n = 0.0;
  double h[3] = {0.0, 0.0, 0.0};
};

ContactResult run(const ContactCoefficients& c, Pair& p, bool setup = false) {
  ContactResult out{};
  evaluate_contact(c, p.d, p.rsq, p.radsum, p.vr, p.wr, p.eta_n, p.h, setup, out);
  return out;
}

constexpr double kTol = 1e-14;

}  // namespace

TEST_CASE("kernel: the normal spring is k_n delta along n, the torque arm half the overlap",
          "[core][contact][kernel]") {
  Pair p;
  const ContactResult r = run(coefficients(), p);
  CHECK(r.f[0] == 250.0);  // 1000 * 1/4
  CHECK(r.f[1] == 0.0);
  CHECK(r.f[2] == 0.0);
  CHECK(r.tor[0] == 0.0);
  CHECK(r.tor[1] == 0.0);
  CHECK(r.tor[2] == 0.0);
  CHECK(r.half_overlap == 0.125);
  CHECK(p.h[0] == 0.0);
  CHECK(p.h[1] == 0.0);
  CHECK(p.h[2] == 0.0);
}

TEST_CASE("kernel: the dashpot is -eta_n v_n, resisting approach and separation alike",
          "[core][contact][kernel]") {
  const ContactCoefficients c = coefficients();
  Pair approach;
  approach.eta_n = 4.0;
  approach.vr[0] = -0.5;                  // i moves towards j
  CHECK(run(c, approach).f[0] == 252.0);  // 250 + 4 * 0.5
  Pair separate;
  separate.eta_n = 4.0;
  separate.vr[0] = 0.5;
  CHECK(run(c, separate).f[0] == 248.0);
  // the normal direction is taken from d: the same contact seen along -z
  Pair below;
  below.d[0] = 0.0;
  below.d[2] = -0.75;
  below.eta_n = 4.0;
  below.vr[2] = 0.5;  // approaching along -z
  const ContactResult r = run(c, below);
  CHECK(r.f[0] == 0.0);
  CHECK(r.f[2] == -252.0);
}

TEST_CASE("kernel: the tangential spring stretches by the contact point's slip times dt",
          "[core][contact][kernel]") {
  ContactCoefficients c = coefficients();
  c.tangential_damping = 0.5;  // eta_t = eta_n / 2
  Pair p;
  p.eta_n = 4.0;
  p.vr[1] = 0.3;  // sliding along +y ...
  p.wr[2] = 0.1;  // ... and rolling: slip = v_t - n x wr = 0.3 - 0.1 along y
  const ContactResult r = run(c, p);
  const double slip = 0.3 - 0.1;
  CHECK(p.h[0] == 0.0);
  CHECK(p.h[1] == Approx(slip * 0.125).epsilon(kTol));
  CHECK(p.h[2] == 0.0);
  // f_t = -eta_t slip - k_t h = -2 * 0.2 - 100 * 0.025 = -2.9, below mu F_n = 125
  CHECK(r.f[0] == 250.0);
  CHECK(r.f[1] == Approx(-2.0 * slip - 100.0 * slip * 0.125).epsilon(kTol));
  // torque = n x f_t = (0, 0, f_t,y)
  CHECK(r.tor[0] == 0.0);
  CHECK(r.tor[1] == 0.0);
  CHECK(r.tor[2] == Approx(-2.9).epsilon(kTol));
}

TEST_CASE("kernel: a spring left out of the tangent plane is rotated back at its length",
          "[core][contact][kernel]") {
  Pair p;
  p.h[0] = 0.01;  // along n: the contact has rotated since the spring was stretched
  p.h[1] = 0.02;
  const ContactResult r = run(coefficients(), p);
  const double length = std::sqrt(0.01 * 0.01 + 0.02 * 0.02);
  CHECK(p.h[0] == 0.0);
  CHECK(p.h[1] == Approx(length).epsilon(kTol));
  CHECK(p.h[2] == 0.0);
  CHECK(r.f[0] == 250.0);
  CHECK(r.f[1] == Approx(-100.0 * length).epsilon(kTol));
  CHECK(r.tor[2] == Approx(-100.0 * length).epsilon(kTol));

  // a normal part below 1e-10 of the Coulomb limit in force is left alone
  Pair tiny;
  tiny.h[0] = 1e-15;  // k_t * 1e-15 = 1e-13 < 1e-10 * 125
  tiny.h[1] = 0.02;
  run(coefficients(), tiny);
  CHECK(tiny.h[0] == 1e-15);
  CHECK(tiny.h[1] == 0.02);
}

TEST_CASE("kernel: the Coulomb cap limits f_t to mu |F_n| and shortens the spring to match",
          "[core][contact][kernel]") {
  ContactCoefficients c = coefficients();
  Pair p;
  p.h[1] = 2.0;   // k_t h = 200 > mu F_n = 125
  p.h[2] = -1.5;  // |h| = 2.5, k_t |h| = 250
  const ContactResult r = run(c, p);
  // f_t = -k_t h scaled by 125 / 250; the spring becomes -f_t / k_t
  CHECK(r.f[0] == 250.0);
  CHECK(r.f[1] == Approx(-100.0).epsilon(kTol));
  CHECK(r.f[2] == Approx(75.0).epsilon(kTol));
  CHECK(p.h[0] == 0.0);
  CHECK(p.h[1] == Approx(1.0).epsilon(kTol));
  CHECK(p.h[2] == Approx(-0.75).epsilon(kTol));
  // |f_t| = mu |F_n|
  CHECK(std::hypot(r.f[1], r.f[2]) == Approx(125.0).epsilon(kTol));
  // n x f_t
  CHECK(r.tor[1] == Approx(-75.0).epsilon(kTol));
  CHECK(r.tor[2] == Approx(-100.0).epsilon(kTol));

  SECTION("with a tangential dashpot the spring carries the capped force less the dashpot's") {
    c.tangential_damping = 1.0;
    Pair q;
    q.eta_n = 4.0;  // eta_t = 4; F_n = 250 (no normal motion)
    q.vr[1] = -10.0;
    // setup: the spring is not advanced; f_t = -eta_t v = 40 along y, under the cap of 125
    const ContactResult s = run(c, q, /*setup=*/true);
    CHECK(s.f[1] == Approx(40.0).epsilon(kTol));
    CHECK(q.h[1] == 0.0);
    // now a stretched spring: h_y = 2 after the step's slip -10 * 1/8 is added to 3.25
    q.h[1] = 3.25;
    const ContactResult t = run(c, q);
    CHECK(q.h[1] == Approx(-1.0 / 100.0 * (125.0 * (-160.0) / 160.0 + 4.0 * -10.0)).epsilon(kTol));
    CHECK(t.f[1] == Approx(-125.0).epsilon(kTol));  // 40 - 100 * 2 = -160, capped to -125
  }
}

TEST_CASE("kernel: a dashpot alone over the cap with no spring gives no tangential force",
          "[core][contact][kernel]") {
  ContactCoefficients c = coefficients();
  c.tangential_damping = 100.0;  // eta_t = 400
  Pair p;
  p.eta_n = 4.0;
  p.vr[1] = 1.0;  // f_t = -400 > mu F_n = 125, and the spring is empty (setup)
  const ContactResult r = run(c, p, /*setup=*/true);
  CHECK(r.f[0] == 250.0);
  CHECK(r.f[1] == 0.0);
  CHECK(r.f[2] == 0.0);
  CHECK(r.tor[2] == 0.0);
}

TEST_CASE("kernel: k_t = 0 is pure viscous friction, capped at mu |F_n|",
          "[core][contact][kernel]") {
  ContactCoefficients c = coefficients();
  c.k_t = 0.0;
  c.tangential_damping = 100.0;  // eta_t = 400
  Pair p;
  p.eta_n = 4.0;
  p.vr[1] = 0.1;  // f_t = -40: under the cap, the spring is advanced but exerts nothing
  ContactResult r = run(c, p);
  CHECK(r.f[1] == Approx(-40.0).epsilon(kTol));
  CHECK(p.h[1] == Approx(0.1 * 0.125).epsilon(kTol));
  // the frame update needs k_t |h.n| > 0: with k_t = 0 a normal part is never removed
  Pair q;
  q.eta_n = 4.0;
  q.h[0] = 0.5;
  q.vr[1] = 1.0;  // f_t = -400: capped to -125 by scaling, the spring left as it is
  r = run(c, q);
  CHECK(q.h[0] == 0.5);
  CHECK(q.h[1] == Approx(0.125).epsilon(kTol));
  CHECK(r.f[1] == Approx(-125.0).epsilon(kTol));
  CHECK(r.tor[2] == Approx(-125.0).epsilon(kTol));
}
