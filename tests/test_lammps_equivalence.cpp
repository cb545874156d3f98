// Chute and LAMMPS integrate the same equations: the same data file, run in both (the
// LAMMPS side with the exported in.chute), gives the same forces at step 0 and the same
// trajectory after a few hundred steps, up to rounding amplified by the chaos of the
// system. Skipped (with a warning) where `lmp` is not on PATH; CI installs lammps.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/neighbor_list.hpp"
#include "core/rng.hpp"
#include "core/simulation.hpp"
#include "experiments/chute_setup.hpp"
#include "storage/lammps_data.hpp"
#include "storage/lammps_input.hpp"
#include "support/storage_fixtures.hpp"
#include "support/missing_tool.hpp"

using namespace chute;
using core::Vec3;

namespace {

constexpr double kAngle = 25.0;
constexpr std::uint64_t kSeed = 20240611;

bool lammps_available() {
  return std::system("command -v lmp > /dev/null 2>&1") == 0;
}

core::SimulationParams chute_params() {
  core::SimulationParams p;
  p.gravity = experiments::chute_gravity(kAngle);
  p.wall_z = 0.0;
  return p;
}

experiments::LammpsModel lammps_model(const core::SimulationParams& p) {
  experiments::LammpsModel m;
  m.contact = p.contact;
  m.dt = p.dt;
  m.angle_deg = kAngle;
  m.wall_z = p.wall_z;
  return m;
}

// A dense, slightly overlapping bidisperse pack on a frozen base: a simple-cubic block of
// fines (spacing 1, diameters 1 to 1.004, so lattice neighbours overlap by up to 0.004)
// whose bottom layer is frozen, under a block of coarse spheres (alpha = 2, spacing 2)
// resting on it with the same small overlap. Random velocities (up to `speed`) and spins
// (up to 3 speed) set every contact sliding and rolling, so the springs, their rotation
// and the Coulomb cap are all exercised.
core::State dense_pack(double lx, double ly, double speed) {
  // A column of sites 0.01 from the periodic boundary x = 0, so that particles cross it
  // within a few hundred steps.
  constexpr double kEdge = 0.01;
  core::State s;
  s.box = {lx, ly};
  const int nx = static_cast<int>(lx), ny = static_cast<int>(ly);
  std::uint64_t id = 0;
  auto u = [&](double lo, double hi, std::uint64_t counter) {
    return core::uniform(lo, hi, kSeed, id, core::Purpose::test, counter);
  };
  auto add = [&](core::Species sp, bool frozen, double d, const Vec3& x) {
    s.particles.add(id, sp, frozen, 0.5 * d, core::sphere_mass(0.5 * d), x);
    if (!frozen) {
      s.particles.velocity.back() =
          Vec3(u(-speed, speed, 4), u(-speed, speed, 5), u(-speed, speed, 6));
      s.particles.angular_velocity.back() = Vec3(
          u(-3 * speed, 3 * speed, 7), u(-3 * speed, 3 * speed, 8), u(-3 * speed, 3 * speed, 9));
    }
    ++id;
  };
  const int fine_layers = 5;
  for (int iz = 0; iz < fine_layers; ++iz)
    for (int iy = 0; iy < ny; ++iy)
      for (int ix = 0; ix < nx; ++ix) {
        const double d = 1.0 + u(0.0, 0.004, 0);
        const Vec3 x(ix + kEdge + u(-1e-3, 1e-3, 1), iy + 0.5 + u(-1e-3, 1e-3, 2),
                     0.5 + iz + u(-1e-3, 1e-3, 3));
        add(core::Species::fine, iz == 0, d, x);
      }
  const double fine_top = fine_layers - 0.5 + 0.5;  // top of the top fine layer
  for (int iz = 0; iz < 2; ++iz)
    for (int iy = 0; iy < ny / 2; ++iy)
      for (int ix = 0; ix < nx / 2; ++ix) {
        const double d = 2.0 + u(0.0, 0.008, 0);
        // centred over a fine site, touching the fine below with an overlap of ~0.002
        const Vec3 x(2 * ix + kEdge, 2 * iy + 0.5, fine_top + 0.5 * d - 0.002 + 2.0 * iz);
        add(core::Species::coarse, false, d, x);
      }
  return s;
}

struct DumpRow {
  std::uint64_t id = 0;
  Vec3 x, v, w, f, t;
};
struct DumpFrame {
  std::uint64_t step = 0;
  std::vector<DumpRow> rows;  // sorted by id (dump_modify sort id)
};

// Reads the frames of the dump that in.chute writes (id type radius x y z vx vy vz omegax
// omegay omegaz fx fy fz tqx tqy tqz, %.17g).
std::vector<DumpFrame> read_dump(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::vector<DumpFrame> frames;
  std::string line;
  while (std::getline(in, line)) {
    if (line != "ITEM: TIMESTEP") continue;
    DumpFrame fr;
    std::getline(in, line);
    fr.step = std::stoull(line);
    std::getline(in, line);  // ITEM: NUMBER OF ATOMS
    std::getline(in, line);
    const std::size_t n = std::stoull(line);
    while (std::getline(in, line) && line.rfind("ITEM: ATOMS", 0) != 0) {
    }
    for (std::size_t k = 0; k < n && std::getline(in, line); ++k) {
      std::istringstream words(line);
      std::vector<std::string> w;
      for (std::string t; words >> t;) w.push_back(t);
      REQUIRE(w.size() == 18);
      auto d = [&](int i) { return std::strtod(w[i].c_str(), nullptr); };
      DumpRow r;
      r.id = std::stoull(w[0]);
      r.x = Vec3(d(3), d(4), d(5));
      r.v = Vec3(d(6), d(7), d(8));
      r.w = Vec3(d(9), d(10), d(11));
      r.f = Vec3(d(12), d(13), d(14));
      r.t = Vec3(d(15), d(16), d(17));
      fr.rows.push_back(r);
    }
    frames.push_back(std::move(fr));
  }
  return frames;
}

// Writes the state and in.chute into `dir`, runs LAMMPS there, returns its dump frames.
std::vector<DumpFrame> run_lammps(const std::filesystem::path& dir, const core::State& start,
                                  const core::SimulationParams& p, std::uint64_t steps) {
  storage::write_lammps_data(dir / "state.data", start, "equivalence test");
  storage::LammpsInputOptions o;
  o.steps = steps;
  o.thermo_every = steps;
  o.dump_every = steps;
  o.skin = p.skin;
  o.final_data = "final.data";
  storage::write_lammps_input(dir / "in.chute", lammps_model(p), o);
  const std::string cmd =
      "cd '" + dir.string() + "' && lmp -in in.chute -log log.lammps -screen none > /dev/null";
  const int rc = std::system(cmd.c_str());
  INFO("LAMMPS log: " << test::read_file(dir / "log.lammps"));
  REQUIRE(rc == 0);
  auto frames = read_dump(dir / "state.dump");
  REQUIRE(frames.size() == 2);
  REQUIRE(frames[0].step == 0);
  REQUIRE(frames[1].step == steps);
  return frames;
}

// x and y differences across the periodic box (LAMMPS remaps only when it re-neighbours).
Vec3 periodic_delta(const Vec3& a, const Vec3& b, const core::Box& box) {
  return Vec3(core::minimum_image(a.x() - b.x(), box.lx, 0.5 * box.lx),
              core::minimum_image(a.y() - b.y(), box.ly, 0.5 * box.ly), a.z() - b.z());
}

// Largest differences between two states (or a state and a dump frame), over particles.
struct Gap {
  double x = 0, v = 0, w = 0;
};
Gap gap(const core::State& a, const core::State& b) {
  Gap g;
  for (std::size_t k = 0; k < a.particles.size(); ++k) {
    g.x = std::max(g.x,
                   periodic_delta(a.particles.position[k], b.particles.position[k], a.box).norm());
    g.v = std::max(g.v, (a.particles.velocity[k] - b.particles.velocity[k]).norm());
    g.w = std::max(g.w, (a.particles.angular_velocity[k] - b.particles.angular_velocity[k]).norm());
  }
  return g;
}
Gap gap(const DumpFrame& f, const core::State& s) {
  Gap g;
  for (std::size_t k = 0; k < s.particles.size(); ++k) {
    const DumpRow& r = f.rows[k];
    g.x = std::max(g.x, periodic_delta(r.x, s.particles.position[k], s.box).norm());
    g.v = std::max(g.v, (r.v - s.particles.velocity[k]).norm());
    g.w = std::max(g.w, (r.w - s.particles.angular_velocity[k]).norm());
  }
  return g;
}

// The chaos yardstick: how far Chute drifts from itself in `steps` when every velocity of
// the start is moved by one ulp. LAMMPS differs from Chute by a few ulps at every step
// (force summation order, separations through ghost images, the Tsuji coefficient 1 ulp
// off), so its distance from Chute should be a small multiple of this.
Gap twin_gap(const core::State& start, const core::SimulationParams& p, std::uint64_t steps) {
  core::State nudged = start;
  for (auto& v : nudged.particles.velocity)
    for (int c = 0; c < 3; ++c) v[c] = std::nextafter(v[c], INFINITY);
  core::Simulation a(start, p), b(nudged, p);
  a.evaluate_forces();
  b.evaluate_forces();
  a.advance(steps);
  b.advance(steps);
  return gap(a.state(), b.state());
}

// Runs `start` for `steps` in both codes and checks forces and torques at step 0 (LAMMPS's
// setup, Chute's evaluate_forces: neither advances the springs) and the state at the end.
// What the run went through, so a test can require re-neighbouring and periodic crossings.
struct Motion {
  std::uint64_t neighbor_builds = 0;  // Chute's, including the first
  std::size_t crossings = 0;          // particles off their starting image at the end
};

Motion check_equivalence(const core::State& start_written, const core::SimulationParams& p,
                         std::uint64_t steps) {
  test::ScratchDir dir;
  const auto frames = run_lammps(dir.path(), start_written, p, steps);

  // Chute from the very same file: what LAMMPS read is what Chute reads.
  const core::State start = storage::read_lammps_data(dir.path() / "state.data", {});
  const std::size_t n = start.particles.size();
  REQUIRE(frames[0].rows.size() == n);
  core::Simulation sim(start, p);
  sim.evaluate_forces();
  const core::State s0 = sim.state();

  // Step 0. Forces are sums of contacts of up to k_n * 0.004 ~ 800; a separation computed
  // through a periodic image carries an error of ulp(L) ~ 2e-15, i.e. k_n * 2e-15 ~ 4e-10 of
  // force, so the tolerance is relative to the largest force, not to each (possibly
  // cancelled) sum.
  double f_max = 0, t_max = 0, df = 0, dt = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const DumpRow& r = frames[0].rows[k];
    REQUIRE(r.id == s0.particles.id[k] + 1);
    f_max = std::max(f_max, s0.particles.force[k].norm());
    t_max = std::max(t_max, s0.particles.torque[k].norm());
    df = std::max(df, (r.f - s0.particles.force[k]).norm());
    dt = std::max(dt, (r.t - s0.particles.torque[k]).norm());
  }
  WARN("step 0, " << n << " particles: max |dF| = " << df << " (max |F| = " << f_max
                  << ", relative " << df / f_max << "), max |dT| = " << dt << " (max |T| = "
                  << t_max << ", relative " << (t_max > 0 ? dt / t_max : 0.0) << ")");
  CHECK(df <= 1e-10 * f_max);
  CHECK(dt <= 1e-10 * std::max(t_max, 1e-300));

  sim.advance(steps);
  const Gap lmp = gap(frames[1], sim.state());
  const Gap twin = twin_gap(start, p, steps);
  WARN("after " << steps << " steps, LAMMPS - Chute: |dx| = " << lmp.x << ", |dv| = " << lmp.v
                << ", |dw| = " << lmp.w << "; Chute with 1-ulp velocity kick: |dx| = " << twin.x
                << ", |dv| = " << twin.v << ", |dw| = " << twin.w);
  // A hundred times the 1-ulp yardstick (measured ~2-3x), and never above 1e-9 d: a real
  // convention difference (a spring sign, a missing frame rotation) shows up as 1e-6 or more.
  CHECK(lmp.x <= std::min(100.0 * twin.x + 1e-15, 1e-9));
  CHECK(lmp.v <= std::min(100.0 * twin.v + 1e-13, 1e-7));
  CHECK(lmp.w <= std::min(100.0 * twin.w + 1e-13, 1e-7));

  // LAMMPS's own write_data of the end state reads back as that state: velocities and
  // spins bit for bit, positions up to the one rounding of LAMMPS's periodic remap.
  const core::State final_lmp = storage::read_lammps_data(dir.path() / "final.data", {});
  REQUIRE(final_lmp.particles.size() == n);
  double x_gap = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const DumpRow& r = frames[1].rows[k];
    CHECK(final_lmp.particles.velocity[k] == r.v);
    CHECK(final_lmp.particles.angular_velocity[k] == r.w);
    CHECK(final_lmp.particles.radius[k] == start.particles.radius[k]);
    CHECK(final_lmp.particles.species[k] == start.particles.species[k]);
    CHECK(final_lmp.particles.frozen[k] == start.particles.frozen[k]);
    x_gap = std::max(x_gap, periodic_delta(final_lmp.particles.position[k], r.x, start.box).norm());
  }
  CHECK(x_gap <= 4e-15);  // ulp of the box length 12

  // Both count periodic crossings alike (Chute at every step, LAMMPS at re-neighbouring
  // and in write_data): the image flags agree particle by particle.
  const core::State end = sim.state();
  Motion m;
  m.neighbor_builds = sim.stats().neighbor_builds;
  for (std::size_t k = 0; k < n; ++k) {
    CHECK(final_lmp.particles.image_x[k] == end.particles.image_x[k]);
    CHECK(final_lmp.particles.image_y[k] == end.particles.image_y[k]);
    m.crossings += end.particles.image_x[k] != 0 || end.particles.image_y[k] != 0;
  }
  WARN(m.neighbor_builds << " neighbor builds in Chute, " << m.crossings
                         << " particles off their starting image at the end");
  return m;
}

}  // namespace

TEST_CASE("Chute and LAMMPS agree on a dense bidisperse pack (paper model)", "[lammps]") {
  if (!lammps_available()) CHUTE_MISSING_TOOL("lmp is not on PATH (apt install lammps)");
  // Fast enough (|v| up to 2) that in 1000 steps the lists are rebuilt, histories carried
  // over, and particles cross the periodic box, where LAMMPS remaps them only when it
  // re-neighbours and Chute every step.
  const Motion m = check_equivalence(dense_pack(12.0, 12.0, 2.0), chute_params(), 1000);
  CHECK(m.neighbor_builds > 1);
  CHECK(m.crossings > 0);
}

TEST_CASE("Chute and LAMMPS agree with tangential damping and another restitution", "[lammps]") {
  if (!lammps_available()) CHUTE_MISSING_TOOL("lmp is not on PATH (apt install lammps)");
  // A tangential dashpot makes the step-0 torques nonzero (the springs start at zero), and
  // e = 0.7 needs another Tsuji input value.
  core::SimulationParams p = chute_params();
  p.contact.tangential_damping = 0.5;
  p.contact.restitution = 0.7;
  p.contact.friction = 0.3;
  check_equivalence(dense_pack(12.0, 12.0, 0.3), p, 400);
}

TEST_CASE("on the floor LAMMPS's wall/gran applies torque with the arm r, Chute r - delta/2",
          "[lammps]") {
  if (!lammps_available()) CHUTE_MISSING_TOOL("lmp is not on PATH (apt install lammps)");
  // Mobile spheres pressed into the bare floor with random velocities and spins (never the
  // case in a chute, where a complete base covers the floor). Forces agree; torques differ
  // by exactly the arm ratio r / (r - delta/2): the one convention the two codes do not
  // share. (Making Chute follow LAMMPS is giving the wall contact its own arm r in
  // gather_forces, core/simulation_forces.cpp; then this test must expect equality.)
  core::SimulationParams p = chute_params();
  p.contact.tangential_damping = 0.5;
  core::State s;
  s.box = {12.0, 12.0};
  for (std::uint64_t id = 0; id < 36; ++id) {
    auto u = [&](double lo, double hi, std::uint64_t c) {
      return core::uniform(lo, hi, kSeed, id, core::Purpose::test, c);
    };
    const double r = 0.5 * u(0.9, 1.1, 0);
    const Vec3 x(2.0 * (id % 6) + 0.5, 2.0 * (id / 6) + 0.5, r - u(1e-4, 2e-3, 1));
    s.particles.add(id, core::Species::fine, false, r, core::sphere_mass(r), x);
    s.particles.velocity.back() = Vec3(u(-0.3, 0.3, 2), u(-0.3, 0.3, 3), u(-0.3, 0.3, 4));
    s.particles.angular_velocity.back() = Vec3(u(-1, 1, 5), u(-1, 1, 6), u(-1, 1, 7));
  }
  test::ScratchDir dir;
  const auto frames = run_lammps(dir.path(), s, p, 1);
  const core::State start = storage::read_lammps_data(dir.path() / "state.data", {});
  core::Simulation sim(start, p);
  sim.evaluate_forces();
  const core::State s0 = sim.state();
  double df = 0, dt_scaled = 0, dt_raw = 0;
  for (std::size_t k = 0; k < s0.particles.size(); ++k) {
    const DumpRow& r = frames[0].rows[k];
    const double rad = s0.particles.radius[k];
    const double half_overlap = 0.5 * (rad - s0.particles.position[k].z());
    const Vec3& t = s0.particles.torque[k];
    df = std::max(df, (r.f - s0.particles.force[k]).norm() / s0.particles.force[k].norm());
    dt_raw = std::max(dt_raw, (r.t - t).norm() / t.norm());
    dt_scaled = std::max(dt_scaled, (r.t - t * (rad / (rad - half_overlap))).norm() / t.norm());
  }
  WARN("floor contacts: relative |dF| " << df << ", |dT| " << dt_raw << " as is, " << dt_scaled
                                        << " after scaling Chute's torque by r / (r - delta/2)");
  CHECK(df < 1e-12);
  CHECK(dt_raw > 1e-5);  // the arms differ by delta/2r ~ 1e-4..2e-3
  CHECK(dt_scaled < 1e-12);
}
