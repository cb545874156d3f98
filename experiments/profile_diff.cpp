#include "experiments/profile_diff.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace chute::experiments {
namespace {

using Member = std::vector<double> Profile::*;

struct FieldInfo {
  std::string_view name;
  Member member;
  bool variance_grid;
};

const FieldInfo kFields[] = {
    {"phi", &Profile::phi, false},
    {"phi_fine", &Profile::phi_fine, false},
    {"phi_coarse", &Profile::phi_coarse, false},
    {"phi_c", &Profile::phi_c, false},
    {"vx", &Profile::vx, false},
    {"vy", &Profile::vy, false},
    {"vz", &Profile::vz, false},
    {"shear_rate", &Profile::shear_rate, false},
    {"weight_fine", &Profile::weight_fine, true},
    {"weight_coarse", &Profile::weight_coarse, true},
    {"var_fine", &Profile::var_fine, true},
    {"var_coarse", &Profile::var_coarse, true},
};

const FieldInfo& field_info(std::string_view field) {
  for (const auto& f : kFields)
    if (f.name == field) return f;
  std::string known;
  for (const auto& n : profile_field_names()) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown profile field \"" + std::string(field) +
                              "\" (known: " + known + ")");
}

void finish(AlignedCurves& c, double& l2, double& max) {
  if (c.x.empty()) return;
  double sum = 0.0, largest = 0.0;
  for (std::size_t k = 0; k < c.x.size(); ++k) {
    const double d = std::abs(c.a[k] - c.b[k]);
    sum += d * d;
    largest = std::max(largest, d);
  }
  l2 = std::sqrt(sum / static_cast<double>(c.x.size()));
  max = largest;
}

void push_if_defined(AlignedCurves& c, double x, double a, double b) {
  if (std::isnan(a) || std::isnan(b)) return;
  c.x.push_back(x);
  c.a.push_back(a);
  c.b.push_back(b);
}

}  // namespace

const std::vector<std::string>& profile_field_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& f : kFields) n.emplace_back(f.name);
    return n;
  }();
  return names;
}

const std::vector<double>& profile_field(const Profile& p, std::string_view field) {
  return p.*field_info(field).member;
}

const ZGrid& profile_field_grid(const Profile& p, std::string_view field) {
  return field_info(field).variance_grid ? p.variance_grid : p.grid;
}

double sample_at(const ZGrid& grid, const std::vector<double>& values, double z) {
  if (grid.count == 0 || values.size() != grid.count || std::isnan(z)) return kNaN;
  const double u = (z - grid.z_min) / grid.width - 0.5;  // position in centre units
  if (u < 0.0 || u > static_cast<double>(grid.count - 1)) return kNaN;
  const auto k = static_cast<std::size_t>(std::floor(u));
  // At a centre the value itself, so equal grids never mix in a NaN neighbour.
  if (grid.centre(k) == z || k + 1 == grid.count) return values[k];
  const double z0 = grid.centre(k), z1 = grid.centre(k + 1);
  const double v0 = values[k], v1 = values[k + 1];
  if (std::isnan(v0) || std::isnan(v1)) return kNaN;
  return v0 + (z - z0) / (z1 - z0) * (v1 - v0);
}

FieldDifference diff_field(const Profile& a, double flow_height_a, const Profile& b,
                           double flow_height_b, std::string_view field,
                           std::size_t scaled_points) {
  FieldDifference out;
  out.field = std::string(field);
  const auto& va = profile_field(a, field);
  const auto& vb = profile_field(b, field);
  const ZGrid& ga = profile_field_grid(a, field);
  const ZGrid& gb = profile_field_grid(b, field);

  if (ga == gb) {
    for (std::size_t k = 0; k < ga.count; ++k)
      push_if_defined(out.on_z, ga.centre(k), va[k], vb[k]);
  } else {
    for (std::size_t k = 0; k < ga.count; ++k)
      push_if_defined(out.on_z, ga.centre(k), va[k], sample_at(gb, vb, ga.centre(k)));
  }
  finish(out.on_z, out.l2_z, out.max_z);

  if (flow_height_a > 0.0 && flow_height_b > 0.0 && scaled_points > 0) {
    for (std::size_t j = 0; j < scaled_points; ++j) {
      const double zeta = (static_cast<double>(j) + 0.5) / static_cast<double>(scaled_points);
      push_if_defined(out.on_scaled, zeta, sample_at(ga, va, zeta * flow_height_a),
                      sample_at(gb, vb, zeta * flow_height_b));
    }
    finish(out.on_scaled, out.l2_scaled, out.max_scaled);
  }
  return out;
}

}  // namespace chute::experiments
