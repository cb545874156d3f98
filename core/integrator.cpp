#include "core/integrator.hpp"

#include <omp.h>

namespace chute::core {

void Integrator::set_constants(const Particles& p, double dt) {
  const double dtf = 0.5 * dt;
  const double dtfrotate = dtf / 0.4;  // I = 0.4 m r^2
  dtf_over_m_.resize(p.size());
  dtf_rot_over_i_.resize(p.size());
  for (std::size_t k = 0; k < p.size(); ++k) {
    dtf_over_m_[k] = dtf / p.mass[k];
    dtf_rot_over_i_[k] = dtfrotate / (p.radius[k] * p.radius[k] * p.mass[k]);
  }
}

void Integrator::permute(const std::vector<std::size_t>& order) {
  for (std::vector<double>* v : {&dtf_over_m_, &dtf_rot_over_i_}) {
    std::vector<double> out(order.size());
    for (std::size_t k = 0; k < order.size(); ++k) out[k] = (*v)[order[k]];
    v->swap(out);
  }
}

bool Integrator::kick_drift_wrap(Particles& p, const Box& box, double dt, const Vec3* built,
                                 double skin) {
  // The rebuild check is made in the same pass, while the new position is in registers.
  int moved = 0;
  const bool parallel = split_.size() > kParallelMin;
  split_.prepare(parallel ? omp_get_max_threads() : 1);
#pragma omp parallel reduction(| : moved) if (parallel)
  {
    const ThreadTimer timer(split_);
    const KickDrift pass{arrays(p), closing_kick_pending_, dt, box.lx, box.ly, built,
                         SkinCheck(box, skin)};
    const auto [first, last] = split_.range(omp_get_thread_num(), omp_get_num_threads());
    moved |= kick_drift(pass, first, last);
  }
  split_.learn();
  closing_kick_pending_ = false;
  return moved != 0;
}

void Integrator::give_closing_kick(Particles& p) {
  if (!closing_kick_pending_) return;
#pragma omp parallel if (split_.size() > kParallelMin)
  {
    const ParticleArrays a = arrays(p);
    const auto [first, last] = split_.range(omp_get_thread_num(), omp_get_num_threads());
    closing_kick(a, first, last);
  }
  closing_kick_pending_ = false;
}

}  // namespace chute::core
