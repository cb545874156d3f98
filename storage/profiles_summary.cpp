#include "storage/profiles_summary.hpp"

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "storage/h5_handles.hpp"
#include "storage/profiles_schema.hpp"

namespace chute::storage::h5 {

namespace {

// A scalar of struct S stored as an attribute: a double or a count. The tables below list
// them in the order they are written, which fixes the file's bytes.
template <class S>
struct AttrField {
  const char* name;
  double S::*f64 = nullptr;
  std::size_t S::*count = nullptr;
};

template <class S>
void write_attrs(hid_t g, const S& s, std::span<const AttrField<S>> fields) {
  for (const auto& f : fields) {
    if (f.f64)
      set_attr(g, f.name, s.*f.f64);
    else
      set_attr_u64(g, f.name, s.*f.count);
  }
}

template <class S>
void read_attrs(hid_t g, S& s, std::span<const AttrField<S>> fields) {
  for (const auto& f : fields) {
    if (f.f64)
      s.*f.f64 = get_attr_double(g, f.name);
    else
      s.*f.count = static_cast<std::size_t>(get_attr_u64(g, f.name));
  }
}

using ex::BagnoldFit;
using ex::Burst;
using ex::Rdf;
using ex::RunSummary;

const AttrField<RunSummary> kSummaryAttrs[] = {
    {"window_start_time", &RunSummary::window_start_time},
    {"window_end_time", &RunSummary::window_end_time},
    {"samples", nullptr, &RunSummary::samples},
    {"flow_height", &RunSummary::flow_height},
    {"rolling_width", &RunSummary::rolling_width},
};

const AttrField<BagnoldFit> kBagnoldAttrs[] = {
    {"amplitude", &BagnoldFit::amplitude},
    {"flow_height", &BagnoldFit::flow_height},
    {"phi0", &BagnoldFit::phi0},
    {"angle_deg", &BagnoldFit::angle_deg},
    {"residual_rms", &BagnoldFit::residual_rms},
    {"r_squared", &BagnoldFit::r_squared},
    {"points", nullptr, &BagnoldFit::points},
};

const AttrField<Rdf> kRdfAttrs[] = {
    {"bin_width", &Rdf::bin_width},
    {"alpha", &Rdf::alpha},
    {"slab_thickness", &Rdf::slab_thickness},
    {"particles", nullptr, &Rdf::particles},
};

// A column of the bursts table: one row per burst. `derived` columns are written for
// readers of the file and computed again, not read, by Chute.
struct BurstColumn {
  const char* name;
  const char* units;
  const char* description;
  std::uint64_t Burst::*step = nullptr;
  double Burst::*f64 = nullptr;
  double (Burst::*derived)() const = nullptr;
};

const BurstColumn kBurstColumns[] = {
    {"start_step", "1", "first step above the release threshold", &Burst::start_step},
    {"peak_step", "1", "step of maximum kinetic energy", &Burst::peak_step},
    {"end_step", "1", "last step above the release threshold", &Burst::end_step},
    {"start_time", "sqrt(d/g)", "burst start", nullptr, &Burst::start_time},
    {"peak_time", "sqrt(d/g)", "burst peak", nullptr, &Burst::peak_time},
    {"end_time", "sqrt(d/g)", "burst end", nullptr, &Burst::end_time},
    {"peak_energy", kEnergyUnit, "kinetic energy at the peak", nullptr, &Burst::peak_energy},
    {"baseline_energy", kEnergyUnit, "running-median baseline at the peak", nullptr,
     &Burst::baseline_energy},
    {"flow_height_start", "d", "H interpolated at the start", nullptr, &Burst::flow_height_start},
    {"flow_height_end", "d", "H interpolated at the end", nullptr, &Burst::flow_height_end},
    {"flow_height_max", "d", "largest H during the burst", nullptr, &Burst::flow_height_max},
    {"delta_flow_height", "d", "flow_height_end - flow_height_start", nullptr, nullptr,
     &Burst::delta_flow_height},
};

// The arrays of the rdf group, each on the scale "r" except r itself.
struct RdfColumn {
  const char* name;
  const char* units;
  const char* description;
  std::vector<double> Rdf::*member;
};

const RdfColumn kRdfColumns[] = {
    {"r", "d", "shell centre", &Rdf::r},
    {"r_normalized", "1", "r / ((1 + alpha) d)", &Rdf::r_normalized},
    {"g_cc", "1", "coarse-coarse radial distribution function", &Rdf::g},
    {"pair_count", "1", "unordered pairs in the shell", &Rdf::pair_count},
    {"ideal_count", "1", "expected pairs, uniform slab", &Rdf::ideal_count},
};

// The steady-state test (experiments/observables_steady.hpp) as attributes of /summary.
struct TrendAttr {
  const char* name;
  double ex::LinearTrend::*member;
};
constexpr TrendAttr kTrendAttrs[] = {{"slope", &ex::LinearTrend::slope},
                                     {"mean", &ex::LinearTrend::mean},
                                     {"change", &ex::LinearTrend::change}};

void write_steady(hid_t g, const ex::SteadyState& st) {
  set_attr_u64(g, "steady", st.steady ? 1 : 0);
  set_attr(g, "steady_span", st.span);
  set_attr(g, "steady_kinetic_energy_tolerance", st.kinetic_energy_tolerance);
  set_attr(g, "steady_flow_height_tolerance", st.flow_height_tolerance);
  for (const auto& [series, trend] : {std::pair{"kinetic_energy", &st.kinetic_energy},
                                      std::pair{"flow_height", &st.flow_height}}) {
    for (const auto& a : kTrendAttrs)
      set_attr(g, ("steady_" + std::string(series) + "_" + a.name).c_str(), trend->*a.member);
    set_attr_u64(g, ("steady_" + std::string(series) + "_samples").c_str(), trend->samples);
  }
  set_attr(g, "steady_definition",
           "steady = 1 when a least-squares line through the total kinetic energy, and one "
           "through H, over the samples of the averaging window each change by at most their "
           "tolerance across it: |slope * steady_span / mean| <= tolerance "
           "(steady_*_change is slope * steady_span / mean; slopes per sqrt(d/g))");
}

ex::SteadyState read_steady(hid_t g) {
  ex::SteadyState st;
  if (!has_attr(g, "steady")) return st;  // format_version 1: not computed
  st.steady = get_attr_u64(g, "steady") != 0;
  st.span = get_attr_double(g, "steady_span");
  st.kinetic_energy_tolerance = get_attr_double(g, "steady_kinetic_energy_tolerance");
  st.flow_height_tolerance = get_attr_double(g, "steady_flow_height_tolerance");
  for (const auto& [series, trend] : {std::pair{"kinetic_energy", &st.kinetic_energy},
                                      std::pair{"flow_height", &st.flow_height}}) {
    for (const auto& a : kTrendAttrs)
      trend->*a.member =
          get_attr_double(g, ("steady_" + std::string(series) + "_" + a.name).c_str());
    trend->samples = get_attr_u64(g, ("steady_" + std::string(series) + "_samples").c_str());
  }
  return st;
}

void write_profile_arrays(hid_t g, const ex::Profile& avg, hid_t z, hid_t zv) {
  ex::Profile p = avg;
  for (const auto& f : profile_fields()) {
    write_array(g, f.name, f.ref(p), f.units, f.description);
    attach(open_dataset(g, f.name), f.on_variance_grid ? zv : z, 0);
  }
  set_attr(g, "clipped_volume", p.clipped_volume);
}

ex::Profile read_profile_arrays(hid_t g, const ProfilesMeta& m) {
  ex::Profile p = ex::Profile::empty(m.grid.grid(), m.grid.variance_grid());
  for (const auto& f : profile_fields()) f.ref(p) = read_doubles(g, f.name);
  p.clipped_volume = get_attr_double(g, "clipped_volume");
  return p;
}

void write_bagnold(hid_t g, const BagnoldFit& f, hid_t z) {
  Hid b = make_group(g, "bagnold");
  write_attrs<BagnoldFit>(b, f, kBagnoldAttrs);
  set_attr(b, "model",
           "vx = A (2/3) sqrt(phi0 g H^3 sin theta) [1 - (1 - z/H)^(3/2)], A least squares");
  write_array(b, "vx_fit", f.fitted, "sqrt(g d)", "fitted Bagnold profile on /summary/z");
  attach(open_dataset(b, "vx_fit"), z, 0);
}

BagnoldFit read_bagnold(hid_t g) {
  Hid b = open_group(g, "bagnold");
  BagnoldFit f;
  read_attrs<BagnoldFit>(b, f, kBagnoldAttrs);
  f.fitted = read_doubles(b, "vx_fit");
  return f;
}

void write_bursts(hid_t g, const std::vector<Burst>& bursts) {
  Hid bu = make_group(g, "bursts");
  std::vector<std::uint64_t> number(bursts.size());
  for (std::size_t k = 0; k < number.size(); ++k) number[k] = k;
  write_array_u64(bu, "burst", number, "1", "burst number, in time order");
  Hid scale = scale_of_itself(bu, "burst");
  for (const auto& c : kBurstColumns) {
    if (c.step) {
      std::vector<std::uint64_t> v;
      for (const auto& b : bursts) v.push_back(b.*c.step);
      write_array_u64(bu, c.name, v, c.units, c.description);
    } else {
      std::vector<double> v;
      for (const auto& b : bursts) v.push_back(c.f64 ? b.*c.f64 : (b.*c.derived)());
      write_array(bu, c.name, v, c.units, c.description);
    }
  }
  for (const auto& c : kBurstColumns) attach(open_dataset(bu, c.name), scale, 0);
}

std::vector<Burst> read_bursts(hid_t g) {
  Hid bu = open_group(g, "bursts");
  std::vector<Burst> bursts;
  for (const auto& c : kBurstColumns) {
    if (c.derived) continue;
    if (c.step) {
      const auto v = read_u64(bu, c.name);
      bursts.resize(std::max(bursts.size(), v.size()));
      for (std::size_t i = 0; i < v.size(); ++i) bursts[i].*c.step = v[i];
    } else {
      const auto v = read_doubles(bu, c.name);
      bursts.resize(std::max(bursts.size(), v.size()));
      for (std::size_t i = 0; i < v.size(); ++i) bursts[i].*c.f64 = v[i];
    }
  }
  return bursts;
}

void write_rdf(hid_t g, const Rdf& r) {
  Hid rg = make_group(g, "rdf");
  write_attrs<Rdf>(rg, r, kRdfAttrs);
  set_attr(rg, "normalization",
           "g = pair_count / ideal_count; ideal = uniform points in the same slab, periodic "
           "in x and y, open in z, of thickness slab_thickness");
  for (const auto& c : kRdfColumns) write_array(rg, c.name, r.*c.member, c.units, c.description);
  Hid rs = scale_of_itself(rg, "r");
  for (const auto& c : kRdfColumns)
    if (c.member != &Rdf::r) attach(open_dataset(rg, c.name), rs, 0);
}

Rdf read_rdf(hid_t g) {
  Hid rg = open_group(g, "rdf");
  Rdf r;
  read_attrs<Rdf>(rg, r, kRdfAttrs);
  for (const auto& c : kRdfColumns) r.*c.member = read_doubles(rg, c.name);
  return r;
}

}  // namespace

void write_summary_group(hid_t file, const RunSummary& s) {
  Hid g = make_group(file, "summary");
  write_attrs<RunSummary>(g, s, kSummaryAttrs);
  set_attr(g, "description",
           "time average over samples with window_start_time < t <= window_end_time: phi "
           "plain mean; phi_c, v as ratios of sums weighted by phi; variances weighted by "
           "each species' weight");
  write_steady(g, s.steady);
  Hid z = write_coordinate(g, "z", s.average.grid.centres(), "d", "profile bin centres");
  Hid zv = write_coordinate(g, "z_variance", s.average.variance_grid.centres(), "d",
                            "variance bin centres");
  write_profile_arrays(g, s.average, z, zv);
  write_array(g, "phi_c_window", s.phi_c_window, "1",
              "rolling mean of phi_c over a window of width rolling_width = 2 d (1 + alpha)");
  attach(open_dataset(g, "phi_c_window"), z, 0);
  write_bagnold(g, s.bagnold, z);
  write_bursts(g, s.bursts);
  if (s.rdf) write_rdf(g, *s.rdf);
}

RunSummary read_summary_group(hid_t file, const ProfilesMeta& m) {
  Hid g = open_group(file, "summary");
  RunSummary s;
  read_attrs<RunSummary>(g, s, kSummaryAttrs);
  s.average = read_profile_arrays(g, m);
  s.steady = read_steady(g);
  s.phi_c_window = read_doubles(g, "phi_c_window");
  s.bagnold = read_bagnold(g);
  s.bursts = read_bursts(g);
  if (exists(g, "rdf")) s.rdf = read_rdf(g);
  return s;
}

bool summary_has_steady(hid_t file) {
  if (!exists(file, "summary")) return false;
  return has_attr(open_group(file, "summary"), "steady");
}

}  // namespace chute::storage::h5
