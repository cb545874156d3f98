// experiments/profile_diff: interpolation at and between bin centres, differences on z
// and on z/H, and the exact zero of a profile compared with itself.
#include <catch2/catch.hpp>
#include <cmath>

#include "experiments/profile_diff.hpp"

using namespace chute::experiments;
using Catch::Matchers::Contains;

namespace {

// phi(z) = a + b z on bins of `width` up to z_max, NaN above `top` (an empty bin).
Profile linear(double width, double z_max, double a, double b, double top) {
  const ZGrid g = ProfileGrid::make(0.0, z_max, width);
  const ZGrid vg = ProfileGrid::make(0.0, z_max, 0.5);
  Profile p = Profile::empty(g, vg);
  for (std::size_t k = 0; k < g.count; ++k) {
    const double z = g.centre(k);
    p.phi[k] = z < top ? a + b * z : 0.0;
    p.phi_c[k] = z < top ? 0.25 + 0.01 * z : kNaN;
    p.vx[k] = z < top ? 0.1 * z : kNaN;
  }
  return p;
}

}  // namespace

TEST_CASE("sample_at returns bin values at centres, interpolates between, NaN outside",
          "[profile_diff]") {
  const ZGrid g{0.0, 0.5, 4};  // centres 0.25 0.75 1.25 1.75
  const std::vector<double> v = {1.0, 3.0, kNaN, 7.0};
  REQUIRE(sample_at(g, v, 0.25) == 1.0);
  REQUIRE(sample_at(g, v, 0.5) == 2.0);
  REQUIRE(sample_at(g, v, 0.75) == 3.0);  // a NaN neighbour does not spoil a centre
  REQUIRE(std::isnan(sample_at(g, v, 1.0)));
  REQUIRE(sample_at(g, v, 1.75) == 7.0);
  REQUIRE(std::isnan(sample_at(g, v, 0.2)));
  REQUIRE(std::isnan(sample_at(g, v, 1.8)));
}

TEST_CASE("a profile diffed with itself is exactly zero on z and on z/H", "[profile_diff]") {
  const Profile p = linear(0.05, 20.0, 0.6, -0.01, 12.0);
  for (const auto& field : profile_field_names()) {
    INFO(field);
    const FieldDifference d = diff_field(p, 12.0, p, 12.0, field);
    if (d.on_z.x.empty()) continue;  // never set in this profile (e.g. variances)
    REQUIRE(d.l2_z == 0.0);
    REQUIRE(d.max_z == 0.0);
    REQUIRE(d.l2_scaled == 0.0);
    REQUIRE(d.max_scaled == 0.0);
  }
  REQUIRE(diff_field(p, 12.0, p, 12.0, "phi").on_z.x.size() == 400);
  REQUIRE(diff_field(p, 12.0, p, 12.0, "phi_c").on_z.x.size() == 240);  // below the top only
}

TEST_CASE(
    "differences on z: a constant offset gives L2 = max = the offset, and other grids are "
    "interpolated",
    "[profile_diff]") {
  const Profile a = linear(0.05, 20.0, 0.6, -0.01, 12.0);
  const Profile b = linear(0.05, 20.0, 0.5, -0.01, 12.0);
  const FieldDifference d = diff_field(a, 12.0, b, 12.0, "phi");
  // 240 of the 400 bins lie below the top; above it phi is 0 in both.
  REQUIRE(d.on_z.x.size() == 400);
  REQUIRE(d.l2_z == Approx(0.1 * std::sqrt(240.0 / 400.0)).epsilon(1e-12));
  REQUIRE(d.max_z == Approx(0.1).epsilon(1e-12));

  // The same linear profile on a coarser grid differs only by interpolation: nothing.
  const Profile coarse = linear(0.2, 20.0, 0.6, -0.01, 20.0);
  const Profile fine = linear(0.05, 20.0, 0.6, -0.01, 20.0);
  const FieldDifference i = diff_field(fine, 20.0, coarse, 20.0, "phi");
  REQUIRE(i.max_z < 1e-12);
  REQUIRE(i.on_z.x.size() > 300);  // fine centres within the coarse centres' span
}

TEST_CASE("on z/H a pile stretched to twice the height lines up with the original",
          "[profile_diff]") {
  // phi(z) = 0.6 - 0.01 z up to H = 10 versus 0.6 - 0.005 z up to H = 20: the same
  // function of z/H, different functions of z.
  const Profile a = linear(0.05, 25.0, 0.6, -0.01, 10.0);
  const Profile b = linear(0.05, 25.0, 0.6, -0.005, 20.0);
  const FieldDifference d = diff_field(a, 10.0, b, 20.0, "phi");
  REQUIRE(d.max_scaled < 1e-12);
  REQUIRE(d.max_z > 0.5);
  REQUIRE(d.on_scaled.x.size() == 200);
  REQUIRE(std::isnan(diff_field(a, kNaN, b, 20.0, "phi").l2_scaled));
}

TEST_CASE("unknown fields are refused naming the known ones", "[profile_diff]") {
  const Profile p = linear(0.05, 20.0, 0.6, -0.01, 12.0);
  REQUIRE_THROWS_WITH(diff_field(p, 1.0, p, 1.0, "speed"),
                      Contains("unknown profile field \"speed\"") && Contains("phi_c"));
  REQUIRE(&profile_field_grid(p, "var_fine") == &p.variance_grid);
  REQUIRE(&profile_field(p, "vx") == &p.vx);
}
