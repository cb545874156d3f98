// The LAMMPS model mapping: the Tsuji damping inversion that makes LAMMPS's damping
// Chute's beta(e) (experiments/lammps_model.hpp).
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "core/contact_law.hpp"
#include "core/simulation.hpp"
#include "experiments/lammps_model.hpp"

using namespace chute;

TEST_CASE("the Tsuji input makes LAMMPS's damping equal Chute's beta(e)", "[lammps]") {
  for (double e : {0.1, 0.5, 0.7, 0.8, 0.9, 0.95, 0.99}) {
    core::ContactParams c;
    c.restitution = e;
    const double beta = c.damping_factor();
    const double x = experiments::tsuji_input(beta);
    INFO("e = " << e << ", beta = " << beta << ", input " << x);
    // The polynomial ends by adding two terms of size up to ~4.5 that nearly cancel, so its
    // values are multiples of their ulp (up to 2^-50): the best input is within half of
    // that, 2^-51 = 4.4e-16, of beta (and exact or 1.4e-17 off for e <= 0.9).
    CHECK(std::fabs(experiments::tsuji_alpha_pair(x) - beta) <= 0x1p-51);
    CHECK(std::fabs(experiments::tsuji_alpha_wall(x) - beta) <= 0x1p-51);
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g", x);
    CHECK(std::strtod(buf, nullptr) == x);  // the printed value is the value
  }
  // The reference README's value for e = 0.9 lands 5e-15 (383 ulp) off in LAMMPS; ours 1 ulp.
  core::ContactParams paper;
  const double beta = paper.damping_factor();
  CHECK(std::fabs(experiments::tsuji_alpha_pair(0.87556105264221173) - beta) > 5e-16);
  CHECK(std::fabs(experiments::tsuji_alpha_pair(experiments::tsuji_input(beta)) - beta) <= 1.4e-17);
  CHECK_THROWS(experiments::tsuji_input(1.5));
}

TEST_CASE("the LAMMPS model is the engine's parameters with the chute angle", "[lammps]") {
  core::SimulationParams p;
  p.contact.k_n = 1234.5;
  p.dt = 2.5e-4;
  p.wall_z = 0.0;
  const experiments::LammpsModel m = experiments::lammps_model(p, 23.5);
  CHECK(m.contact.k_n == 1234.5);
  CHECK(m.dt == 2.5e-4);
  CHECK(m.angle_deg == 23.5);
  CHECK(m.wall_z == 0.0);
  p.wall_z.reset();
  CHECK_FALSE(experiments::lammps_model(p, 0.0).wall_z);
}
