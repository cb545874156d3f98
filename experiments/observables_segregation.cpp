#include "experiments/observables_segregation.hpp"

#include <cmath>

#include "experiments/profile_bins.hpp"

namespace chute::experiments {

double flow_height(const Profile& profile, double threshold) {
  for (std::size_t k = profile.phi.size(); k-- > 0;) {
    if (profile.phi[k] >= threshold) return profile.grid.upper(k);
  }
  return kNaN;
}

SegregationSample segregation(const core::Particles& p, double h) {
  bins::SegregationSums<double> sums;
  for (std::size_t i : id_order(p)) sums.add(p, i);
  return bins::finish_segregation(sums.mass, sums.mass_z, h);
}

SegregationSample SegregationNormalizer::apply(SegregationSample s) {
  if (!reference) reference = s.index;
  const double ref = *reference;
  s.index_normalized = (ref != 0.0 && std::isfinite(ref)) ? s.index / ref : kNaN;
  return s;
}

}  // namespace chute::experiments
