// Profiles, flow height, segregation index, time averages and kinetic energy, checked
// against hand-built configurations whose values are known analytically.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <numeric>

#include "experiments/observables_average.hpp"
#include "experiments/observables_energy.hpp"
#include "experiments/observables_segregation.hpp"
#include "experiments/profiles.hpp"
#include "support/profile_bits.hpp"

using namespace chute;
using namespace chute::experiments;

namespace {

using test::same_bits_or_nan;

constexpr double pi = std::numbers::pi;

double sphere_volume(double r) {
  return 4.0 / 3.0 * pi * r * r * r;
}

void add(core::Particles& p, core::Species s, double r, const core::Vec3& x,
         const core::Vec3& v = core::Vec3::Zero(), bool frozen = false) {
  const std::size_t i = p.add(p.size() + 1, s, frozen, r, core::sphere_mass(r), x);
  p.velocity[i] = v;
}

// Simple-cubic layers of spheres of radius a/2 on spacing a filling z in [z0, z0 + n a).
void sc_layers(core::Particles& p, core::Species s, double a, double box, double z0, int n) {
  const int m = static_cast<int>(std::lround(box / a));
  for (int k = 0; k < n; ++k) {
    for (int j = 0; j < m; ++j) {
      for (int i = 0; i < m; ++i) {
        add(p, s, 0.5 * a, {(i + 0.5) * a, (j + 0.5) * a, z0 + (k + 0.5) * a});
      }
    }
  }
}

// Integral of phi over the bins (= solid volume / box area).
double integrated_phi(const Profile& prof) {
  double sum = 0.0;
  for (double f : prof.phi) sum += f * prof.grid.width;
  return sum;
}

// Mean of phi over the bins whose centres lie in [z_lo, z_hi).
double mean_phi(const Profile& prof, double z_lo, double z_hi) {
  double sum = 0.0;
  int n = 0;
  for (std::size_t k = 0; k < prof.grid.count; ++k) {
    const double z = prof.grid.centre(k);
    if (z >= z_lo && z < z_hi) {
      sum += prof.phi[k];
      ++n;
    }
  }
  return sum / n;
}

ProfileGrid grid(double z_max, double bin = 0.01, double vbin = 0.5) {
  ProfileGrid g;
  g.z_min = 0.0;
  g.z_max = z_max;
  g.bin_width = bin;
  g.variance_bin_width = vbin;
  return g;
}

}  // namespace

TEST_CASE("a single sphere integrates to its volume", "[observables][profiles]") {
  const core::Box box{10.0, 10.0};
  for (double r : {0.5, 0.45, 1.1, 4.0}) {
    for (double z : {5.0, 5.2345678, 6.005, 7.0001}) {
      core::Particles p;
      add(p, core::Species::fine, r, {3.3, 4.4, z});
      const Profile prof = compute_profile(p, box, grid(15.0));
      const double volume = integrated_phi(prof) * box.lx * box.ly;
      CHECK(volume == Approx(sphere_volume(r)).epsilon(1e-6));
      CHECK(std::abs(volume - sphere_volume(r)) < 1e-12 * sphere_volume(r));
      CHECK(prof.clipped_volume == 0.0);
      // The variance grid sees the same volume.
      double vsum = 0.0;
      for (double w : prof.weight_fine) vsum += w * prof.variance_grid.width;
      CHECK(vsum * box.lx * box.ly == Approx(sphere_volume(r)).epsilon(1e-12));
    }
  }
}

TEST_CASE("slab volumes match the cross-section integral", "[observables][profiles]") {
  // A thin centred slab: pi w (r^2 - w^2/12), from integrating pi (r^2 - u^2) directly.
  const double r = 0.7, w = 0.01;
  CHECK(sphere_slab_volume(r, -w / 2, w / 2) ==
        Approx(pi * w * (r * r - w * w / 12.0)).epsilon(1e-14));
  // A cap of height h: pi h^2 (3 r - h) / 3.
  const double h = 0.3;
  CHECK(sphere_slab_volume(r, r - h, 10.0) == Approx(pi * h * h * (3 * r - h) / 3).epsilon(1e-14));
  CHECK(sphere_slab_volume(r, 2.0, 3.0) == 0.0);
  CHECK(sphere_slab_volume(r, 0.2, 0.1) == 0.0);
}

TEST_CASE("a sphere cut by the grid ends is split into binned and clipped volume",
          "[observables][profiles]") {
  const core::Box box{5.0, 5.0};
  core::Particles p;
  add(p, core::Species::coarse, 2.0, {1.0, 1.0, 0.5});   // through z_min = 0
  add(p, core::Species::coarse, 2.0, {3.0, 3.0, 9.25});  // through z_max = 10
  const Profile prof = compute_profile(p, box, grid(10.0));
  const double inside = integrated_phi(prof) * box.lx * box.ly;
  const double expected_clipped =
      sphere_slab_volume(2.0, -2.0, -0.5) + sphere_slab_volume(2.0, 0.75, 2.0);
  CHECK(prof.clipped_volume == Approx(expected_clipped).epsilon(1e-12));
  CHECK(inside + prof.clipped_volume == Approx(2 * sphere_volume(2.0)).epsilon(1e-12));
}

TEST_CASE("a simple-cubic lattice has packing density pi/6", "[observables][profiles]") {
  const core::Box box{6.0, 6.0};
  core::Particles p;
  sc_layers(p, core::Species::fine, 1.0, box.lx, 0.0, 8);
  const Profile prof = compute_profile(p, box, grid(8.0));
  CHECK(mean_phi(prof, 0.0, 8.0) == Approx(pi / 6).epsilon(1e-10));
  // Any whole period averages to pi/6, aligned with the layers or not.
  CHECK(mean_phi(prof, 2.0, 3.0) == Approx(pi / 6).epsilon(1e-10));
  CHECK(mean_phi(prof, 2.3, 3.3) == Approx(pi / 6).epsilon(1e-10));
  // Locally phi(z) = pi (r^2 - u^2) / a^2: the bin at a layer's centre and at contact.
  const std::size_t centre = 250;  // [2.50, 2.51)
  CHECK(prof.phi[centre] == Approx(sphere_slab_volume(0.5, 0.0, 0.01) / 0.01).epsilon(1e-12));
  CHECK(prof.phi[centre] == Approx(pi * 0.25).epsilon(1e-3));
  // The bin above the touching points at z = 3 holds one cap of height 0.01 per cell.
  CHECK(prof.phi[300] == Approx(pi * 0.01 * 0.01 * (1.5 - 0.01) / 3 / 0.01).epsilon(1e-10));
  // Mobile fines only: phi_c vanishes, v is zero.
  CHECK(prof.phi_c[centre] == 0.0);
  CHECK(prof.vx[centre] == 0.0);
}

TEST_CASE("an FCC lattice has packing density pi/(3 sqrt 2)", "[observables][profiles]") {
  const double a = 1.5;                         // cubic lattice constant
  const double r = a / (2.0 * std::sqrt(2.0));  // nearest neighbours touch
  const int cells = 4, layers = 5;
  const core::Box box{cells * a, cells * a};
  const double basis[4][3] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  core::Particles p;
  for (int k = 0; k < layers; ++k) {
    for (int j = 0; j < cells; ++j) {
      for (int i = 0; i < cells; ++i) {
        for (const auto& b : basis) {
          add(p, core::Species::fine, r, {(i + b[0]) * a, (j + b[1]) * a, (k + b[2]) * a + 1.0});
        }
      }
    }
  }
  const Profile prof = compute_profile(p, box, grid(10.0));
  // Bins fully inside the crystal over whole periods of a: [1 + a, 1 + 3a).
  CHECK(mean_phi(prof, 1.0 + a, 1.0 + 3 * a) == Approx(pi / (3 * std::sqrt(2.0))).epsilon(1e-10));
  CHECK(mean_phi(prof, 1.0 + a, 1.0 + 3 * a) == Approx(0.7405).epsilon(1e-4));
}

TEST_CASE("phi_c and v_x of a layered arrangement match by construction",
          "[observables][profiles]") {
  const core::Box box{8.0, 8.0};
  core::Particles p;
  sc_layers(p, core::Species::fine, 1.0, box.lx, 0.0, 4);    // fines in [0, 4)
  sc_layers(p, core::Species::coarse, 2.0, box.lx, 4.0, 2);  // coarse in [4, 8)
  // A mixed plane at z = 10.005 (the centre of bin 1000): 4 coarse (r = 1) and 9 fines.
  const double zc = 10.005, w = 0.01;
  for (int i = 0; i < 4; ++i) {
    add(p, core::Species::coarse, 1.0, {1.0 + 2 * i, 1.0, zc}, {2.0, 0.0, 0.0});
  }
  for (int i = 0; i < 9; ++i) {
    add(p, core::Species::fine, 0.5, {0.5 + 0.8 * i, 5.0, zc}, {1.0, 0.0, 0.0});
  }
  const Profile prof = compute_profile(p, box, grid(12.0));
  // Touching points at z = 4 may leave rounding-level slivers across the interface.
  for (std::size_t k = 0; k < 400; ++k) CHECK(prof.phi_c[k] < 1e-9);
  for (std::size_t k = 400; k < 800; ++k) {
    if (prof.phi[k] > 1e-9) CHECK(prof.phi_c[k] > 1.0 - 1e-9);
  }
  CHECK(mean_phi(prof, 0.0, 4.0) == Approx(pi / 6).epsilon(1e-10));
  CHECK(mean_phi(prof, 4.0, 8.0) == Approx(pi / 6).epsilon(1e-10));
  // The mixed bin: centred thin slabs of area pi w (r^2 - w^2/12).
  const double vc = 4 * pi * w * (1.0 - w * w / 12.0);
  const double vf = 9 * pi * w * (0.25 - w * w / 12.0);
  const std::size_t k = 1000;
  CHECK(prof.grid.lower(k) < zc);
  CHECK(prof.grid.upper(k) > zc);
  CHECK(prof.phi_c[k] == Approx(vc / (vc + vf)).epsilon(1e-12));
  CHECK(prof.phi[k] == Approx((vc + vf) / (w * box.lx * box.ly)).epsilon(1e-12));
  CHECK(prof.phi_coarse[k] + prof.phi_fine[k] == Approx(prof.phi[k]).epsilon(1e-15));
  CHECK(prof.vx[k] == Approx((2.0 * vc + 1.0 * vf) / (vc + vf)).epsilon(1e-12));
  // Empty bins have no composition or velocity.
  CHECK(std::isnan(prof.phi_c[1150]));
  CHECK(std::isnan(prof.vx[1150]));
}

TEST_CASE("velocity variances are per species about the species' bin mean",
          "[observables][profiles]") {
  const core::Box box{10.0, 10.0};
  core::Particles p;
  // Four equal fines in one plane: mean (2, 0, 0); deviations (+-1, 0, 0) and (0, +-1, 0).
  const core::Vec3 vf[4] = {{1, 0, 0}, {3, 0, 0}, {2, 1, 0}, {2, -1, 0}};
  for (int i = 0; i < 4; ++i) add(p, core::Species::fine, 0.5, {1.0 + 2 * i, 2.0, 6.25}, vf[i]);
  // Two coarse moving at 10 +- 0.5 in z only: its variance must not mix with the fines'.
  add(p, core::Species::coarse, 1.0, {2.0, 7.0, 6.25}, {10.0, 0.0, 0.5});
  add(p, core::Species::coarse, 1.0, {6.0, 7.0, 6.25}, {10.0, 0.0, -0.5});
  // Variance bins of 2.5: every particle lies entirely in bin 2, [5, 7.5).
  const ProfileGrid g = grid(10.0, 0.01, 2.5);
  const Profile prof = compute_profile(p, box, g);
  const std::size_t k = 2;
  CHECK(prof.var_fine_xyz[0][k] == Approx(0.5).epsilon(1e-12));
  CHECK(prof.var_fine_xyz[1][k] == Approx(0.5).epsilon(1e-12));
  CHECK(std::abs(prof.var_fine_xyz[2][k]) < 1e-15);
  CHECK(prof.var_fine[k] == Approx(1.0).epsilon(1e-12));
  CHECK(prof.var_coarse_xyz[2][k] == Approx(0.25).epsilon(1e-12));
  CHECK(prof.var_coarse[k] == Approx(0.25).epsilon(1e-12));
  CHECK(prof.weight_fine[k] == Approx(4 * sphere_volume(0.5) / (2.5 * 100)).epsilon(1e-12));
  CHECK(std::isnan(prof.var_fine[0]));  // no fines below z = 2.5
}

TEST_CASE("profiles ignore the frozen base and the memory order", "[observables][profiles]") {
  const core::Box box{6.0, 6.0};
  core::Particles p;
  sc_layers(p, core::Species::fine, 1.0, box.lx, 1.0, 3);
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.velocity[i] = {0.1 * static_cast<double>(i % 7), 0.01 * static_cast<double>(i % 3), 0.0};
  }
  const Profile mobile = compute_profile(p, box, grid(6.0));
  core::Particles with_base = p;
  for (int i = 0; i < 6; ++i) {
    add(with_base, core::Species::coarse, 1.0, {1.0 * i, 3.0, 0.5}, {5, 5, 5}, true);
  }
  const Profile base_excluded = compute_profile(with_base, box, grid(6.0));
  CHECK(base_excluded.phi == mobile.phi);
  CHECK(same_bits_or_nan(base_excluded.vx, mobile.vx));

  ProfileGrid with_frozen = grid(6.0);
  with_frozen.include_frozen = true;
  CHECK(integrated_phi(compute_profile(with_base, box, with_frozen)) >
        integrated_phi(mobile) + 0.5);

  // Reversing the memory order changes nothing, to the bit.
  core::Particles reversed = p;
  std::vector<std::size_t> order(p.size());
  std::iota(order.rbegin(), order.rend(), std::size_t{0});
  reversed.permute(order);
  const Profile r = compute_profile(reversed, box, grid(6.0));
  CHECK(r.phi == mobile.phi);
  CHECK(same_bits_or_nan(r.vx, mobile.vx));
  CHECK(same_bits_or_nan(r.var_fine, mobile.var_fine));
}

TEST_CASE("flow height is the upper edge of the highest bin with phi >= 0.35",
          "[observables][profiles]") {
  const core::Box box{8.0, 8.0};
  core::Particles p;
  sc_layers(p, core::Species::fine, 1.0, box.lx, 0.0, 6);
  sc_layers(p, core::Species::coarse, 2.0, box.lx, 6.0, 3);  // top layer centred at 11
  const Profile prof = compute_profile(p, box, grid(15.0));
  // SC layer of radius r on spacing 2r: phi(z) = pi (r^2 - u^2) / (4 r^2), which reaches
  // 0.35 at u = r sqrt(1 - 1.4 / pi). Bins average phi over their width, so the last
  // bin at or above 0.35 ends within one bin width of that crossing.
  const double crossing = 11.0 + std::sqrt(1.0 - 1.4 / pi);
  const double h = flow_height(prof);
  CHECK(std::abs(h - crossing) <= 0.01);
  const auto top = static_cast<std::size_t>(std::lround(h / 0.01)) - 1;
  CHECK(prof.phi[top] >= 0.35);
  CHECK(prof.phi[top + 1] < 0.35);
  CHECK(prof.phi[top + 150] < 0.35);  // nothing dense above
  CHECK(std::isnan(flow_height(Profile::empty(prof.grid, prof.variance_grid))));
}

TEST_CASE("segregation index: +1 stacked, -1 inverted", "[observables][profiles]") {
  const core::Box box{8.0, 8.0};
  // Stacked (usual segregation, the paper's initial state): fines [0, 6), coarse [6, 12).
  core::Particles stacked;
  sc_layers(stacked, core::Species::fine, 1.0, box.lx, 0.0, 6);
  sc_layers(stacked, core::Species::coarse, 2.0, box.lx, 6.0, 3);
  // Inverted (reverse segregation): coarse [0, 6), fines [6, 12).
  core::Particles inverted;
  sc_layers(inverted, core::Species::coarse, 2.0, box.lx, 0.0, 3);
  sc_layers(inverted, core::Species::fine, 1.0, box.lx, 6.0, 6);

  // With H the true top of the pile: COM_f = 3, COM_c = 9, index exactly +-1.
  const SegregationSample up = segregation(stacked, 12.0);
  CHECK(up.com_fine == Approx(3.0).epsilon(1e-14));
  CHECK(up.com_coarse == Approx(9.0).epsilon(1e-14));
  CHECK(up.index == Approx(1.0).epsilon(1e-14));
  CHECK(segregation(inverted, 12.0).index == Approx(-1.0).epsilon(1e-14));

  // With the measured H (slightly below the top, as phi drops below 0.35 inside the
  // top layer) the index is a few percent off unity: the paper's reason to normalize.
  const double h_up = flow_height(compute_profile(stacked, box, grid(15.0)));
  const SegregationSample measured = segregation(stacked, h_up);
  CHECK(measured.index == Approx(12.0 / h_up).epsilon(1e-14));
  CHECK(measured.index > 1.0);
  CHECK(measured.index < 1.05);
  const double h_down = flow_height(compute_profile(inverted, box, grid(15.0)));
  const SegregationSample m_down = segregation(inverted, h_down);
  CHECK(m_down.index < -1.0);
  CHECK(m_down.index > -1.10);

  // The frozen base never enters the centres of mass.
  core::Particles with_base = stacked;
  add(with_base, core::Species::coarse, 1.0, {1, 1, -1}, core::Vec3::Zero(), true);
  CHECK(segregation(with_base, 12.0).com_coarse == up.com_coarse);

  SegregationNormalizer norm;
  CHECK(norm.apply(measured).index_normalized == 1.0);
  SegregationSample later = measured;
  later.index = 0.5 * measured.index;
  CHECK(norm.apply(later).index_normalized == Approx(0.5).epsilon(1e-15));
  SegregationNormalizer restored{measured.index};  // on resume
  CHECK(restored.apply(later).index_normalized == Approx(0.5).epsilon(1e-15));
}

TEST_CASE("central differences and rolling means", "[observables][profiles]") {
  const ZGrid g{0.0, 0.1, 50};
  std::vector<double> f(g.count);
  for (std::size_t k = 0; k < g.count; ++k) f[k] = 3.0 * g.centre(k) * g.centre(k);
  const auto d = central_difference(f, g.width);
  for (std::size_t k = 1; k + 1 < g.count; ++k) {
    CHECK(d[k] == Approx(6.0 * g.centre(k)).epsilon(1e-9));  // exact for a parabola
  }
  CHECK(d[0] == Approx((f[1] - f[0]) / 0.1));
  f[20] = kNaN;
  const auto d2 = central_difference(f, g.width);
  CHECK(d2[21] == Approx((f[22] - f[21]) / 0.1));  // one-sided next to the hole
  CHECK(d2[20] == Approx((f[21] - f[19]) / 0.2));  // a one-bin hole is bridged
  std::vector<double> top(f.begin(), f.end());
  for (std::size_t k = 30; k < top.size(); ++k) top[k] = kNaN;  // empty above a surface
  const auto d3 = central_difference(top, g.width);
  CHECK(d3[29] == Approx((top[29] - top[28]) / 0.1));
  CHECK(std::isnan(d3[30]));

  // A step from 0 to 1 at z = 2.5, rolled over a window of 1.0 (bins within +-0.5):
  // 11 bins per window, so each bin nearer the step gains 1/11.
  std::vector<double> step(g.count);
  for (std::size_t k = 0; k < g.count; ++k) step[k] = g.centre(k) > 2.5 ? 1.0 : 0.0;
  const auto rolled = rolling_mean(step, g, 1.0);
  CHECK(rolled[10] == 0.0);
  CHECK(rolled[24] == Approx(5.0 / 11.0));  // bins 19..29, of which 25..29 are 1
  CHECK(rolled[25] == Approx(6.0 / 11.0));
  CHECK(rolled[40] == 1.0);
  CHECK(rolled[0] == 0.0);  // truncated window at the end still averages
  std::vector<double> holed(g.count, 2.0);
  holed[49] = kNaN;
  const auto rh = rolling_mean(holed, g, 1.0);
  CHECK(rh[45] == 2.0);
  CHECK(std::isnan(rh[49]));
}

TEST_CASE("time averages are ratios of sums over the window", "[observables][profiles]") {
  const ZGrid g{0.0, 1.0, 3}, vg{0.0, 3.0, 1};
  Profile a = Profile::empty(g, vg), b = Profile::empty(g, vg);
  a.phi = {0.6, 0.2, 0.0};
  a.phi_coarse = {0.3, 0.2, 0.0};
  a.phi_fine = {0.3, 0.0, 0.0};
  a.phi_c = {0.5, 1.0, kNaN};
  a.vx = {1.0, 2.0, kNaN};
  a.vy = a.vz = {0.0, 0.0, kNaN};
  b.phi = {0.6, 0.6, 0.1};
  b.phi_coarse = {0.0, 0.6, 0.1};
  b.phi_fine = {0.6, 0.0, 0.0};
  b.phi_c = {0.0, 1.0, 1.0};
  b.vx = {3.0, 4.0, 5.0};
  b.vy = b.vz = {0.0, 0.0, 0.0};
  a.weight_fine = {0.1};
  a.var_fine = {2.0};
  b.weight_fine = {0.3};
  b.var_fine = {4.0};
  ProfileAccumulator acc;
  acc.add(a);
  acc.add(b);
  const Profile m = acc.mean();
  CHECK(acc.count() == 2);
  CHECK(m.phi[0] == Approx(0.6));
  CHECK(m.phi_c[0] == Approx(0.25));
  CHECK(m.phi_c[1] == Approx(1.0));
  CHECK(m.vx[0] == Approx(2.0));
  CHECK(m.vx[1] == Approx((0.2 * 2.0 + 0.6 * 4.0) / 0.8));
  CHECK(m.vx[2] == Approx(5.0));  // empty in the first sample: only the second counts
  CHECK(m.phi[2] == Approx(0.05));
  CHECK(m.var_fine[0] == Approx((0.1 * 2.0 + 0.3 * 4.0) / 0.4));
  CHECK(std::isnan(m.var_coarse[0]));
  CHECK(m.shear_rate[1] == Approx((m.vx[2] - m.vx[0]) / 2.0));
  CHECK_THROWS(ProfileAccumulator().mean());

  // The paper's window: snapshots every 200 tau, the final 2000 tau -> 10 samples.
  const double dt = 5e-5;
  const AveragingWindow w = AveragingWindow::from_time(100 * 200.0, 2000.0, dt);
  int inside = 0;
  for (int s = 0; s <= 100; ++s) inside += w.contains(s * 200.0) ? 1 : 0;
  CHECK(inside == 10);
  CHECK_FALSE(w.contains(90 * 200.0));
  CHECK(w.contains(91 * 200.0));
  CHECK(AveragingWindow::from_time(10.0, 0.0, dt).contains(0.0));
  // The demo's window (every 5, the final 50, dt 1.5e-4): 10 samples, not 11. In steps,
  // 40 rounded intervals of 33333 ended 13 steps early and let t = 150 in.
  const AveragingWindow demo = AveragingWindow::from_time(200.0, 50.0, 1.5e-4);
  int demo_inside = 0;
  for (int k = 0; k <= 40; ++k) demo_inside += demo.contains(k * 5.0) ? 1 : 0;
  CHECK(demo_inside == 10);
  CHECK_FALSE(demo.contains(150.0));
  // Half a step of rounding either way does not move a sample across the start.
  CHECK_FALSE(demo.contains(150.0 + 0.4 * 1.5e-4));
  CHECK(demo.contains(155.0 - 0.4 * 1.5e-4));
  CHECK_FALSE(demo.unlimited(0.0));
  CHECK(AveragingWindow::from_time(1.0, 5.0, 1.5e-4).unlimited(0.0));
}

TEST_CASE("kinetic energy splits into translation and rotation", "[observables][profiles]") {
  core::Particles p;
  add(p, core::Species::fine, 0.5, {1, 1, 1}, {1.0, 2.0, 2.0});
  add(p, core::Species::coarse, 1.0, {3, 3, 3}, {0.0, 0.0, 1.0});
  add(p, core::Species::fine, 0.5, {5, 5, 0}, {9.0, 9.0, 9.0}, true);  // frozen: not counted
  p.angular_velocity[1] = {0.0, 2.0, 0.0};
  const auto e = kinetic_energy(p, 7, 0.25);
  const double m0 = core::sphere_mass(0.5), m1 = core::sphere_mass(1.0);
  CHECK(e.step == 7);
  CHECK(e.time == 0.25);
  CHECK(e.translational == Approx(0.5 * m0 * 9.0 + 0.5 * m1 * 1.0).epsilon(1e-14));
  CHECK(e.rotational == Approx(0.5 * 0.4 * m1 * 1.0 * 4.0).epsilon(1e-14));
  CHECK(e.total() == Approx(e.translational + e.rotational));
}
