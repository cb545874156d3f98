#include "experiments/lammps_model.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace chute::experiments {
namespace {

// x^n by binary powering, operation for operation as LAMMPS MathSpecial::powint.
double powint(double x, int n) {
  if (x == 0.0) return 0.0;
  double yy = 1.0, ww = x;
  for (int nn = n; nn != 0; nn >>= 1, ww *= ww)
    if (nn & 1) yy *= ww;
  return yy;
}

}  // namespace

std::string lammps_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

LammpsModel lammps_model(const core::SimulationParams& params, double angle_deg) {
  LammpsModel m;
  m.contact = params.contact;
  m.dt = params.dt;
  m.angle_deg = angle_deg;
  m.wall_z = params.wall_z;
  return m;
}

double tsuji_alpha_pair(double c) {
  return 1.2728 - 4.2783 * c + 11.087 * (c * c) - 22.348 * (c * c * c) + 27.467 * powint(c, 4) -
         18.022 * powint(c, 5) + 4.8218 * powint(c, 6);
}

double tsuji_alpha_wall(double c) {
  return 1.2728 - 4.2783 * c + 11.087 * std::pow(c, 2) - 22.348 * std::pow(c, 3) +
         27.467 * std::pow(c, 4) - 18.022 * std::pow(c, 5) + 4.8218 * std::pow(c, 6);
}

double tsuji_input(double beta) {
  // The polynomial falls monotonically from 1.2728 at c = 0 to its root just above c = 1.
  double lo = 0.0, hi = 1.1;
  if (!(beta <= tsuji_alpha_pair(lo) && beta >= tsuji_alpha_pair(hi)))
    throw std::invalid_argument("damping ratio " + lammps_number(beta) +
                                " is outside the range of LAMMPS's Tsuji polynomial on [0, 1.1] "
                                "(restitution below ~0.08)");
  for (int k = 0; k < 200 && hi - lo > 1e-15; ++k) {
    const double mid = 0.5 * (lo + hi);
    (tsuji_alpha_pair(mid) > beta ? lo : hi) = mid;
  }
  double c = 0.5 * (lo + hi);
  // Newton polish with the analytic derivative; the bracket already holds ~1e-15.
  for (int k = 0; k < 4; ++k) {
    const double d = -4.2783 + 2 * 11.087 * c - 3 * 22.348 * c * c + 4 * 27.467 * powint(c, 3) -
                     5 * 18.022 * powint(c, 4) + 6 * 4.8218 * powint(c, 5);
    c -= (tsuji_alpha_pair(c) - beta) / d;
  }
  // The evaluated polynomial is noisy at the ulp level (it cancels ~8 digits), so the
  // nearest double to the true root is not necessarily the best input: try the
  // neighbours, keep the one whose worse error (pair or wall) is smallest.
  double best = c, best_err = INFINITY;
  double y = c;
  for (int k = 0; k < 64; ++k) y = std::nextafter(y, -INFINITY);
  for (int k = 0; k <= 128; ++k, y = std::nextafter(y, INFINITY)) {
    const double err =
        std::max(std::fabs(tsuji_alpha_pair(y) - beta), std::fabs(tsuji_alpha_wall(y) - beta));
    if (err < best_err) {
      best_err = err;
      best = y;
    }
  }
  return best;
}

LammpsContact lammps_contact(const core::ContactParams& c) {
  if (auto err = c.validate(); !err.empty()) throw std::invalid_argument(err);
  LammpsContact out;
  out.beta = c.damping_factor();
  out.tsuji = out.beta == 0.0 ? 0.0 : tsuji_input(out.beta);
  const auto num = lammps_number;
  out.keywords = "hooke " + num(c.k_n) + " " + (out.beta == 0.0 ? "0.0" : num(out.tsuji)) +
                 " tangential linear_history " + num(c.k_t()) + " " + num(c.tangential_damping) +
                 " " + num(c.friction);
  // e = 1: no dissipation at all. Tsuji's polynomial has no exact zero, velocity damping
  // with coefficient 0 does.
  out.keywords += out.beta == 0.0 ? " damping velocity" : " damping tsuji";
  return out;
}

}  // namespace chute::experiments
