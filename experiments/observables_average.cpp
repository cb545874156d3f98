#include "experiments/observables_average.hpp"

#include <cmath>
#include <stdexcept>

#include "experiments/profiles.hpp"

namespace chute::experiments {

AveragingWindow AveragingWindow::from_time(double end_time, double width, double dt) {
  AveragingWindow w;
  w.end_time = end_time;
  w.width = width > 0.0 ? width : 0.0;
  w.tolerance = 0.5 * dt;
  return w;
}

bool AveragingWindow::unlimited(double first_time) const {
  return width == 0.0 || end_time - width < first_time - tolerance;
}

bool AveragingWindow::contains(double time) const {
  if (time > end_time + tolerance) return false;
  return width == 0.0 || time > end_time - width + tolerance;
}

std::uint64_t AveragingWindow::first_step(std::uint64_t end_step, double dt) const {
  if (width == 0.0) return 0;
  // A sample in the window is at most width / dt + 1/2 steps before the last (each step is
  // its nominal time rounded); one more step of margin costs one profile read.
  const double back = std::floor(width / dt + 0.5) + 1.0;
  return back >= static_cast<double>(end_step) ? 0 : end_step - static_cast<std::uint64_t>(back);
}

namespace {
void add_into(std::vector<double>& sum, const std::vector<double>& x) {
  for (std::size_t k = 0; k < sum.size(); ++k) sum[k] += x[k];
}
}  // namespace

void ProfileAccumulator::add(const Profile& p) {
  const std::size_t n = p.grid.count;
  const std::size_t nv = p.variance_grid.count;
  // A profile read without its arrays (storage::ReadOptions) must not be averaged.
  for (const auto* v : {&p.phi, &p.phi_fine, &p.phi_coarse, &p.vx, &p.vy, &p.vz}) {
    if (v->size() != n) throw std::invalid_argument("ProfileAccumulator: profile arrays missing");
  }
  for (const auto* v : {&p.weight_fine, &p.weight_coarse, &p.var_fine, &p.var_coarse,
                        &p.var_fine_xyz[0], &p.var_fine_xyz[1], &p.var_fine_xyz[2],
                        &p.var_coarse_xyz[0], &p.var_coarse_xyz[1], &p.var_coarse_xyz[2]}) {
    if (v->size() != nv) throw std::invalid_argument("ProfileAccumulator: profile arrays missing");
  }
  if (count_ == 0) {
    sum_ = Profile::empty(p.grid, p.variance_grid);
    for (auto& s : sum_phi_v_) s.assign(n, 0.0);
    // var_* hold the weighted sums; start them at zero rather than NaN.
    for (auto* v : {&sum_.var_fine, &sum_.var_coarse}) v->assign(nv, 0.0);
    for (int c = 0; c < 3; ++c) {
      sum_.var_fine_xyz[c].assign(nv, 0.0);
      sum_.var_coarse_xyz[c].assign(nv, 0.0);
    }
  } else if (!(p.grid == sum_.grid) || !(p.variance_grid == sum_.variance_grid)) {
    throw std::invalid_argument("ProfileAccumulator: samples on different grids");
  }
  ++count_;
  add_into(sum_.phi, p.phi);
  add_into(sum_.phi_fine, p.phi_fine);
  add_into(sum_.phi_coarse, p.phi_coarse);
  const std::vector<double>* v[3] = {&p.vx, &p.vy, &p.vz};
  for (std::size_t k = 0; k < n; ++k) {
    if (!(p.phi[k] > 0.0)) continue;  // v is NaN there; it carries no weight anyway
    for (int c = 0; c < 3; ++c) sum_phi_v_[c][k] += p.phi[k] * (*v[c])[k];
  }
  add_into(sum_.weight_fine, p.weight_fine);
  add_into(sum_.weight_coarse, p.weight_coarse);
  for (std::size_t k = 0; k < nv; ++k) {
    if (p.weight_fine[k] > 0.0) {
      sum_.var_fine[k] += p.weight_fine[k] * p.var_fine[k];
      for (int c = 0; c < 3; ++c)
        sum_.var_fine_xyz[c][k] += p.weight_fine[k] * p.var_fine_xyz[c][k];
    }
    if (p.weight_coarse[k] > 0.0) {
      sum_.var_coarse[k] += p.weight_coarse[k] * p.var_coarse[k];
      for (int c = 0; c < 3; ++c) {
        sum_.var_coarse_xyz[c][k] += p.weight_coarse[k] * p.var_coarse_xyz[c][k];
      }
    }
  }
  sum_.clipped_volume += p.clipped_volume;
}

Profile ProfileAccumulator::mean() const {
  if (count_ == 0) throw std::logic_error("ProfileAccumulator::mean: no samples");
  const double n_samples = static_cast<double>(count_);
  Profile out = Profile::empty(sum_.grid, sum_.variance_grid);
  for (std::size_t k = 0; k < out.grid.count; ++k) {
    out.phi[k] = sum_.phi[k] / n_samples;
    out.phi_fine[k] = sum_.phi_fine[k] / n_samples;
    out.phi_coarse[k] = sum_.phi_coarse[k] / n_samples;
    if (sum_.phi[k] > 0.0) {
      out.phi_c[k] = sum_.phi_coarse[k] / sum_.phi[k];
      out.vx[k] = sum_phi_v_[0][k] / sum_.phi[k];
      out.vy[k] = sum_phi_v_[1][k] / sum_.phi[k];
      out.vz[k] = sum_phi_v_[2][k] / sum_.phi[k];
    }
  }
  out.shear_rate = central_difference(out.vx, out.grid.width);
  for (std::size_t k = 0; k < out.variance_grid.count; ++k) {
    out.weight_fine[k] = sum_.weight_fine[k] / n_samples;
    out.weight_coarse[k] = sum_.weight_coarse[k] / n_samples;
    if (sum_.weight_fine[k] > 0.0) {
      out.var_fine[k] = sum_.var_fine[k] / sum_.weight_fine[k];
      for (int c = 0; c < 3; ++c)
        out.var_fine_xyz[c][k] = sum_.var_fine_xyz[c][k] / sum_.weight_fine[k];
    }
    if (sum_.weight_coarse[k] > 0.0) {
      out.var_coarse[k] = sum_.var_coarse[k] / sum_.weight_coarse[k];
      for (int c = 0; c < 3; ++c) {
        out.var_coarse_xyz[c][k] = sum_.var_coarse_xyz[c][k] / sum_.weight_coarse[k];
      }
    }
  }
  out.clipped_volume = sum_.clipped_volume / n_samples;
  return out;
}

}  // namespace chute::experiments
