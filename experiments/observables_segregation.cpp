#include "experiments/observables_segregation.hpp"

#include <cmath>

namespace chute::experiments {

double flow_height(const Profile& profile, double threshold) {
  for (std::size_t k = profile.phi.size(); k-- > 0;) {
    if (profile.phi[k] >= threshold) return profile.grid.upper(k);
  }
  return kNaN;
}

SegregationSample segregation(const core::Particles& p, double h) {
  SegregationSample out;
  out.flow_height = h;
  double m[2] = {0.0, 0.0};
  double mz[2] = {0.0, 0.0};
  for (std::size_t i : id_order(p)) {
    if (p.frozen[i] != 0) continue;
    const int s = p.species[i] == core::Species::coarse ? 1 : 0;
    m[s] += p.mass[i];
    mz[s] += p.mass[i] * p.position[i].z();
  }
  if (m[0] > 0.0) out.com_fine = mz[0] / m[0];
  if (m[1] > 0.0) out.com_coarse = mz[1] / m[1];
  if (h > 0.0) out.index = 2.0 * (out.com_coarse - out.com_fine) / h;
  return out;
}

SegregationSample SegregationNormalizer::apply(SegregationSample s) {
  if (!reference) reference = s.index;
  const double ref = *reference;
  s.index_normalized = (ref != 0.0 && std::isfinite(ref)) ? s.index / ref : kNaN;
  return s;
}

}  // namespace chute::experiments
