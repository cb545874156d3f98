// One evaluation of the contact law for one touching pair (or particle and wall).
//
// Follows LAMMPS `pair_style granular` (hooke, damping tsuji, tangential linear_history)
// operation by operation, so that the two codes agree to rounding: the normal n points
// from j to i, the stored tangential displacement is the one seen by i, and the torque arm
// is the distance from each centre to the middle of the overlap, r - delta/2.
#pragma once

#include <cmath>

namespace chute::core {

struct ContactCoefficients {
  double k_n;
  double k_t;
  double friction;
  double damping_factor;      // beta(e): eta_n = beta * sqrt(k_n m_eff)
  double tangential_damping;  // eta_t / eta_n
  double dt;
};

// Below this relative size a history component along n is not worth re-projecting away
// (LAMMPS uses the same threshold, so both codes take the same branch).
inline constexpr double kFrameUpdateEpsilon = 1e-10;

struct ContactResult {
  double f[3];    // force on i; j receives -f
  double tor[3];  // n x f_t; torque on k is -(r_k - half_overlap) * tor
  double half_overlap;
};

// Inputs: separation d = x_i - x_j (minimum image), rsq = |d|^2 < (r_i + r_j)^2, relative
// velocity vr = v_i - v_j, wr = r_i w_i + r_j w_j, the pair's normal damping coefficient
// eta_n = beta sqrt(k_n m_eff) and its history h (updated in place unless `setup`).
inline void evaluate_contact(const ContactCoefficients& c, const double d[3], double rsq,
                             double radsum, const double vr[3], const double wr[3], double eta_n,
                             double h[3], bool setup, ContactResult& out) {
  const double r = std::sqrt(rsq);
  const double rinv = 1.0 / r;
  const double nx = d[0] * rinv, ny = d[1] * rinv, nz = d[2] * rinv;

  // normal: elastic spring plus dashpot on the normal relative velocity
  const double vnnr = vr[0] * nx + vr[1] * ny + vr[2] * nz;
  const double vn1 = nx * vnnr, vn2 = ny * vnnr, vn3 = nz * vnnr;
  const double delta = radsum - r;
  const double f_elastic = c.k_n * delta;
  const double f_damp = -eta_n * vnnr;
  const double fn_total = f_elastic + f_damp;
  const double fs_crit = c.friction * std::fabs(fn_total);

  // relative tangential velocity at the contact point
  const double vt1 = vr[0] - vn1, vt2 = vr[1] - vn2, vt3 = vr[2] - vn3;
  const double vtr1 = vt1 - (nz * wr[1] - ny * wr[2]);
  const double vtr2 = vt2 - (nx * wr[2] - nz * wr[0]);
  const double vtr3 = vt3 - (ny * wr[0] - nx * wr[1]);
  const double damp_t = c.tangential_damping * eta_n;

  if (!setup) {
    // Keep the spring in the tangent plane as the contact rotates: remove its normal part
    // and restore its length, then stretch it by the tangential motion of this step.
    const double rsht = h[0] * nx + h[1] * ny + h[2] * nz;
    if (std::fabs(rsht) * c.k_t > kFrameUpdateEpsilon * fs_crit) {
      const double shrmag = std::sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]);
      h[0] -= rsht * nx;
      h[1] -= rsht * ny;
      h[2] -= rsht * nz;
      const double prjmag = std::sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]);
      const double scale = prjmag > 0.0 ? shrmag / prjmag : 0.0;
      h[0] *= scale;
      h[1] *= scale;
      h[2] *= scale;
    }
    h[0] += vtr1 * c.dt;
    h[1] += vtr2 * c.dt;
    h[2] += vtr3 * c.dt;
  }

  double fs1 = -damp_t * vtr1, fs2 = -damp_t * vtr2, fs3 = -damp_t * vtr3;
  fs1 -= c.k_t * h[0];
  fs2 -= c.k_t * h[1];
  fs3 -= c.k_t * h[2];

  // Coulomb: cap the tangential force at mu |F_n| and shorten the spring to match.
  const double fs = std::sqrt(fs1 * fs1 + fs2 * fs2 + fs3 * fs3);
  if (fs > fs_crit) {
    const double shrmag = std::sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]);
    if (shrmag != 0.0 && c.k_t > 0.0) {
      const double ratio = fs_crit / fs;
      h[0] = -1.0 / c.k_t * (fs_crit * fs1 / fs + damp_t * vtr1);
      h[1] = -1.0 / c.k_t * (fs_crit * fs2 / fs + damp_t * vtr2);
      h[2] = -1.0 / c.k_t * (fs_crit * fs3 / fs + damp_t * vtr3);
      fs1 *= ratio;
      fs2 *= ratio;
      fs3 *= ratio;
    } else if (c.k_t > 0.0) {
      fs1 = fs2 = fs3 = 0.0;
    } else {
      // no spring: pure viscous friction, capped
      const double ratio = fs_crit / fs;
      fs1 *= ratio;
      fs2 *= ratio;
      fs3 *= ratio;
    }
  }

  out.f[0] = nx * fn_total + fs1;
  out.f[1] = ny * fn_total + fs2;
  out.f[2] = nz * fn_total + fs3;
  out.tor[0] = ny * fs3 - nz * fs2;
  out.tor[1] = nz * fs1 - nx * fs3;
  out.tor[2] = nx * fs2 - ny * fs1;
  out.half_overlap = 0.5 * delta;
}

}  // namespace chute::core
