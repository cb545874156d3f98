#include "provenance/manifest/manifest_adapters.hpp"

namespace chute::provenance {

experiments::PileSpec pile_spec(const Manifest& m) {
  experiments::PileSpec s;
  s.alpha = m.particles.alpha;
  s.coarse_mass_fraction = m.particles.coarse_mass_fraction;
  s.size_spread = m.particles.size_spread;
  s.seed = m.particles.seed;
  s.length = m.geometry.length;
  s.width = m.geometry.width;
  s.resting_height = m.geometry.resting_height;
  s.base_coarse_coverage = m.geometry.base_coarse_coverage;
  s.base_diameter = m.geometry.base_diameter;
  s.base_layout = experiments::parse_base_layout(m.geometry.base_layout);
  s.layout = experiments::parse_layout(m.initial.layout);
  return s;
}

experiments::ChuteModel chute_model(const Manifest& m) {
  return {m.contact, m.run.dt, m.run.angle_deg};
}

core::SimulationParams simulation_params(const Manifest& m, bool tilted) {
  return experiments::simulation_params(chute_model(m), tilted);
}

experiments::ProfileGrid profile_grid(const Manifest& m) {
  return experiments::profile_grid({m.geometry.resting_height, m.particles.alpha,
                                    m.output.bin_width, m.output.variance_bin_width});
}

experiments::SettleSpec settle_spec(const Manifest& m) {
  return {m.run.dt, m.run.settle_max_time, m.run.settle_kinetic_energy};
}

experiments::SummaryOptions summary_options(const Manifest& m) {
  experiments::SummaryOptions so;
  so.average_window = m.output.average_window;
  so.dt = m.run.dt;
  so.alpha = m.particles.alpha;
  so.bagnold.phi0 = m.output.bagnold_phi0;
  so.bagnold.angle_deg = m.run.angle_deg;
  so.bursts.factor = m.output.burst_factor;
  return so;
}

storage::SnapshotOptions snapshot_options(const Manifest& m) {
  storage::SnapshotOptions o;
  o.format = storage::parse_snapshot_format(m.output.snapshot_format);
  o.compress = m.output.snapshot_compress;
  return o;
}

experiments::Summation summation(const Manifest& m) {
  return m.output.summation == "exact" ? experiments::Summation::exact
                                       : experiments::Summation::id_order;
}

}  // namespace chute::provenance
