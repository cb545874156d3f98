#include "experiments/sampling_sums.hpp"

#include <stdexcept>

#include "core/byte_pack.hpp"
#include "core/owned_sums.hpp"
#include "experiments/profile_bins.hpp"

namespace chute::experiments {
namespace {

using core::ExactSum;

constexpr const char* kProfileSums = "experiments.profile";
constexpr const char* kVarianceSums = "experiments.profile_variance";

void put_grid(core::BytePacker& out, const ProfileGrid& g) {
  out.put(g.z_min);
  out.put(g.z_max);
  out.put(g.bin_width);
  out.put(g.variance_bin_width);
  out.put<std::uint8_t>(g.include_frozen ? 1 : 0);
}

ProfileGrid get_grid(core::ByteReader& in) {
  ProfileGrid g;
  g.z_min = in.get<double>();
  g.z_max = in.get<double>();
  g.bin_width = in.get<double>();
  g.variance_bin_width = in.get<double>();
  g.include_frozen = in.get<std::uint8_t>() != 0;
  return g;
}

// Every sum of a pass in one fixed order: how a rank's sums become one vector to reduce
// and the reduced vector becomes the sums again.
template <class Fn>
void for_each_sum(bins::ProfileBins<ExactSum>& b, bins::SegregationSums<ExactSum>& seg, Fn&& fn) {
  for (ExactSum& x : b.volume_fine) fn(x);
  for (ExactSum& x : b.volume_coarse) fn(x);
  for (auto& v : b.momentum)
    for (ExactSum& x : v) fn(x);
  fn(b.clipped_volume);
  for (int s = 0; s < 2; ++s) {
    for (ExactSum& x : b.variance_volume[s]) fn(x);
    for (auto& v : b.variance_momentum[s])
      for (ExactSum& x : v) fn(x);
  }
  for (int s = 0; s < 2; ++s) {
    fn(seg.mass[s]);
    fn(seg.mass_z[s]);
  }
}

template <class Fn>
void for_each_sum(bins::VarianceSquares<ExactSum>& sq, Fn&& fn) {
  for (int s = 0; s < 2; ++s)
    for (auto& v : sq.squares[s])
      for (ExactSum& x : v) fn(x);
}

// Fills every sum visited by `visit` from `values`, which must hold exactly as many.
template <class Visit>
void unflatten(const std::vector<ExactSum>& values, const char* name, Visit&& visit) {
  std::size_t k = 0;
  visit([&](ExactSum& x) {
    if (k >= values.size()) throw std::logic_error(std::string(name) + ": too few sums");
    x = values[k++];
  });
  if (k != values.size()) throw std::logic_error(std::string(name) + ": too many sums");
}

std::vector<ExactSum> profile_sums(const core::Particles& p, std::size_t owned, const core::Box&,
                                   const std::string& args) {
  core::ByteReader in(args);
  const ProfileGrid grid = get_grid(in);
  const ZGrid g = grid.grid(), vg = grid.variance_grid();
  bins::ProfileBins<ExactSum> b(g.count, vg.count);
  bins::SegregationSums<ExactSum> seg;
  for (std::size_t i = 0; i < owned; ++i) {
    b.add(p, i, grid, g, vg);
    seg.add(p, i);
  }
  std::vector<ExactSum> out;
  for_each_sum(b, seg, [&](ExactSum& x) { out.push_back(x); });
  return out;
}

std::vector<ExactSum> variance_sums(const core::Particles& p, std::size_t owned, const core::Box&,
                                    const std::string& args) {
  core::ByteReader in(args);
  const ProfileGrid grid = get_grid(in);
  const ZGrid vg = grid.variance_grid();
  bins::VarianceMeans mean;
  for (int s = 0; s < 2; ++s) {
    mean[s].resize(vg.count);
    for (core::Vec3& m : mean[s]) m = in.vec();
  }
  bins::VarianceSquares<ExactSum> sq(vg.count);
  for (std::size_t i = 0; i < owned; ++i) sq.add(p, i, grid, vg, mean);
  std::vector<ExactSum> out;
  for_each_sum(sq, [&](ExactSum& x) { out.push_back(x); });
  return out;
}

}  // namespace

void register_sampling_sums() {
  core::register_owned_sums(kProfileSums, &profile_sums);
  core::register_owned_sums(kVarianceSums, &variance_sums);
}

SumsSource sums_of(const core::Simulation& sim) {
  return [&sim](const std::string& name, const std::string& args) {
    return sim.owned_sums(name, args);
  };
}

SumsSource sums_of(const core::State& state) {
  return [&state](const std::string& name, const std::string& args) {
    return core::find_owned_sums(name)(state.particles, state.particles.size(), state.box, args);
  };
}

TimedProfile exact_profile_sample(const SumsSource& sums, const core::Box& box,
                                  const ProfileGrid& grid, SegregationNormalizer& normalizer,
                                  std::uint64_t step, double time) {
  register_sampling_sums();  // this process's; the other ranks' are the CLI's
  TimedProfile sample;
  sample.step = step;
  sample.time = time;
  Profile& out = sample.profile;
  out = Profile::empty(grid.grid(), grid.variance_grid());
  const double area = box.lx * box.ly;
  if (!(area > 0.0)) throw std::invalid_argument("exact_profile_sample: box area must be > 0");

  core::BytePacker args;
  put_grid(args, grid);
  bins::ProfileBins<ExactSum> b(out.grid.count, out.variance_grid.count);
  bins::SegregationSums<ExactSum> seg;
  unflatten(sums(kProfileSums, args.str()), kProfileSums,
            [&](auto&& fn) { for_each_sum(b, seg, fn); });
  const bins::ProfileTotals totals = bins::totals_of(b);
  const bins::VarianceMeans mean = bins::variance_means(totals);

  for (int s = 0; s < 2; ++s)
    for (const core::Vec3& m : mean[s]) args.put(m);
  bins::VarianceSquares<ExactSum> sq(out.variance_grid.count);
  unflatten(sums(kVarianceSums, args.str()), kVarianceSums,
            [&](auto&& fn) { for_each_sum(sq, fn); });
  bins::finish_profile(totals, {bins::values_of(sq.squares[0]), bins::values_of(sq.squares[1])},
                       area, out);

  const std::array<double, 2> mass{seg.mass[0].value(), seg.mass[1].value()};
  const std::array<double, 2> mass_z{seg.mass_z[0].value(), seg.mass_z[1].value()};
  sample.segregation = normalizer.apply(bins::finish_segregation(mass, mass_z, flow_height(out)));
  return sample;
}

KineticEnergySample exact_kinetic_energy(const SumsSource& sums, std::uint64_t step, double time) {
  const std::vector<ExactSum> e = sums(core::kKineticEnergySums, {});
  KineticEnergySample out;
  out.step = step;
  out.time = time;
  out.translational = e.at(0).value();
  out.rotational = e.at(1).value();
  return out;
}

}  // namespace chute::experiments
