#include "storage/lammps_input.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>

#include "storage/errors.hpp"

namespace chute::storage {

namespace {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// x^n by binary powering, operation for operation as LAMMPS MathSpecial::powint.
double powint(double x, int n) {
  if (x == 0.0) return 0.0;
  double yy = 1.0, ww = x;
  for (int nn = n; nn != 0; nn >>= 1, ww *= ww)
    if (nn & 1) yy *= ww;
  return yy;
}

// The contact law as LAMMPS keywords, shared by pair_coeff and fix wall/gran so the two
// can never disagree. `damping` is the Tsuji input value (or 0 with damping velocity).
std::string law(const core::ContactParams& c, double tsuji) {
  const double beta = c.damping_factor();
  std::string s = "hooke " + num(c.k_n) + " " + (beta == 0.0 ? "0.0" : num(tsuji)) +
                  " tangential linear_history " + num(c.k_t()) + " " + num(c.tangential_damping) +
                  " " + num(c.friction);
  // e = 1: no dissipation at all. Tsuji's polynomial has no exact zero, velocity damping
  // with coefficient 0 does.
  s += beta == 0.0 ? " damping velocity" : " damping tsuji";
  return s;
}

}  // namespace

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
    throw std::invalid_argument("damping ratio " + num(beta) +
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

std::string lammps_input_text(const LammpsModel& m, const LammpsInputOptions& o) {
  if (auto err = m.contact.validate(); !err.empty()) throw std::invalid_argument(err);
  const double beta = m.contact.damping_factor();
  const double tsuji = beta == 0.0 ? 0.0 : tsuji_input(beta);
  const std::string contact = law(m.contact, tsuji);

  std::string s;
  s += "# in.chute: Chute's contact model and chute geometry for LAMMPS (29 Sep 2021, GRANULAR).\n";
  s += "# Written by `chute export-lammps`; run with `lmp -in in.chute` next to " + o.data_file +
       ".\n";
  s += "#\n";
  s += "# - Contact history (tangential springs) does not travel in a data file: this run starts\n";
  s += "#   with fresh contacts, as a Chute run started from the same file does.\n";
  s += "# - LAMMPS's setup computes forces without advancing the springs, like Chute's\n";
  s += "#   Simulation::evaluate_forces(); after it both integrate velocity Verlet (nve/sphere).\n";
  s += "# - damping tsuji " + num(tsuji) + " makes LAMMPS's Tsuji polynomial return\n";
  s += "#   " + num(tsuji_alpha_pair(tsuji)) + " (pair) and " + num(tsuji_alpha_wall(tsuji)) +
       " (wall/gran),\n";
  s += "#   Chute's beta(e) = -2 ln e / sqrt(pi^2 + ln^2 e) = " + num(beta) +
       " for e = " + num(m.contact.restitution) + ".\n";
  s += "# - Keep ONE run command: this LAMMPS's fix wall/gran re-applies the Tsuji polynomial\n";
  s += "#   to its damping at every run (init), so a second run has the wrong floor damping.\n";
  s += "# - fix wall/gran applies torque with the arm r; Chute uses r - delta/2 as for pairs.\n";
  s += "#   Only mobile spheres touching the floor feel it (none, above a complete base).\n";
  s += "# - Numbers are literal %.17g: equal-style variables would round them to 15 digits.\n";
  s += "\n";
  s += "variable steps index " + std::to_string(o.steps) + "\n";
  s += "variable data index " + o.data_file + "\n";
  s += "variable thermo_every index " + std::to_string(o.thermo_every) + "\n";
  s += "variable dump_every index " + std::to_string(o.dump_every) + "\n";
  s += "variable dump_file index " + o.dump_file + "\n";
  s += "\n";
  s += "units lj\n";
  s += "atom_style sphere\n";
  s += "dimension 3\n";
  s += "# periodic in x and y; z open: fixed bottom below the base, shrink-wrapped top\n";
  s += "boundary p p fm\n";
  s += "newton on\n";
  s += "comm_modify vel yes\n";
  s += "read_data ${data}\n";
  s += "\n";
  s += "# types: 1 fine, 2 coarse, 3 fine base, 4 coarse base\n";
  s += "group base type 3 4\n";
  s += "group mobile subtract all base\n";
  s += "\n";
  s += "pair_style granular\n";
  s += "pair_coeff * * " + contact + "\n";
  s += "neighbor " + num(o.skin) + " bin\n";
  s += "neigh_modify delay 0 every 1 check yes exclude group base base\n";
  s += "timestep " + num(m.dt) + "\n";
  s += "\n";
  s += "# Per-step force order as in Chute: contacts, then the floor, then gravity.\n";
  s += "fix integrate mobile nve/sphere\n";
  if (m.wall_z)
    s += "fix floor mobile wall/gran granular " + contact + " zplane " + num(*m.wall_z) + " NULL\n";
  // LAMMPS's chute style is g (sin theta, 0, -cos theta), Chute's convention.
  s += "fix gravity mobile gravity 1.0 chute " + num(m.angle_deg) + "\n";
  s += "fix base base freeze\n";
  s += "\n";
  s += "compute translational mobile ke\n";
  s += "compute rotational mobile erotate/sphere\n";
  s += "variable kinetic equal c_translational+c_rotational\n";
  s += "thermo_style custom step atoms v_kinetic cpu\n";
  s += "thermo_modify norm no\n";
  s += "thermo ${thermo_every}\n";
  s += "if \"${dump_every} > 0\" then &\n";
  s += "  \"dump state all custom ${dump_every} ${dump_file} id type radius x y z vx vy vz "
       "omegax omegay omegaz fx fy fz tqx tqy tqz\" &\n";
  s += "  \"dump_modify state format float %.17g sort id\"\n";
  s += "run ${steps}\n";
  if (!o.final_data.empty()) s += "write_data " + o.final_data + "\n";
  return s;
}

void write_lammps_input(const std::filesystem::path& path, const LammpsModel& model,
                        const LammpsInputOptions& options) {
  const std::string text = lammps_input_text(model, options);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  out.close();
  if (!out) throw StorageError(path.string() + ": cannot write the LAMMPS input");
}

}  // namespace chute::storage
