#include "storage/profiles_schema.hpp"

#include <cstring>

#include "storage/h5_handles.hpp"

namespace chute::storage::h5 {

namespace {

// The fields of a profile sample, in the order they are created and written.
#define CHUTE_FIELD(member) [](ex::Profile& p) -> std::vector<double>& { return p.member; }
constexpr ProfileField kProfileFields[] = {
    {"phi", false, "1", "solid area fraction (exact slab volume / bin volume)", CHUTE_FIELD(phi)},
    {"phi_fine", false, "1", "solid area fraction of fine particles", CHUTE_FIELD(phi_fine)},
    {"phi_coarse", false, "1", "solid area fraction of coarse particles", CHUTE_FIELD(phi_coarse)},
    {"phi_c", false, "1", "coarse share of the solid area, phi_coarse / phi", CHUTE_FIELD(phi_c)},
    {"vx", false, "sqrt(g d)", "area-weighted mean velocity, flow direction", CHUTE_FIELD(vx)},
    {"vy", false, "sqrt(g d)", "area-weighted mean velocity, span direction", CHUTE_FIELD(vy)},
    {"vz", false, "sqrt(g d)", "area-weighted mean velocity, gradient direction", CHUTE_FIELD(vz)},
    {"shear_rate", false, "sqrt(g/d)", "d vx / dz, central differences", CHUTE_FIELD(shear_rate)},
    {"weight_fine", true, "1", "solid area fraction of fines on the variance grid",
     CHUTE_FIELD(weight_fine)},
    {"weight_coarse", true, "1", "solid area fraction of coarse on the variance grid",
     CHUTE_FIELD(weight_coarse)},
    {"var_fine", true, "g d", "fine <|v - <v>_f|^2>, all three components summed",
     CHUTE_FIELD(var_fine)},
    {"var_fine_x", true, "g d", "fine velocity variance, x component",
     CHUTE_FIELD(var_fine_xyz[0])},
    {"var_fine_y", true, "g d", "fine velocity variance, y component",
     CHUTE_FIELD(var_fine_xyz[1])},
    {"var_fine_z", true, "g d", "fine velocity variance, z component",
     CHUTE_FIELD(var_fine_xyz[2])},
    {"var_coarse", true, "g d", "coarse <|v - <v>_c|^2>, all three components summed",
     CHUTE_FIELD(var_coarse)},
    {"var_coarse_x", true, "g d", "coarse velocity variance, x component",
     CHUTE_FIELD(var_coarse_xyz[0])},
    {"var_coarse_y", true, "g d", "coarse velocity variance, y component",
     CHUTE_FIELD(var_coarse_xyz[1])},
    {"var_coarse_z", true, "g d", "coarse velocity variance, z component",
     CHUTE_FIELD(var_coarse_xyz[2])},
};
#undef CHUTE_FIELD

constexpr ScalarField kSampleScalars[] = {
    {"profiles/time", "sqrt(d/g)",
     "nominal flow time of the sample, k * profile_every (the step is the nearest to it)",
     [](ex::TimedProfile& s) -> double& { return s.time; }},
    {"profiles/clipped_volume", "d^3", "solid volume outside the z grid",
     [](ex::TimedProfile& s) -> double& { return s.profile.clipped_volume; }},
    {"series/flow_height", "d", "H: upper edge of the highest bin with phi >= 0.35",
     [](ex::TimedProfile& s) -> double& { return s.segregation.flow_height; }},
    {"series/com_fine", "d", "mass-weighted mean z of the mobile fines",
     [](ex::TimedProfile& s) -> double& { return s.segregation.com_fine; }},
    {"series/com_coarse", "d", "mass-weighted mean z of the mobile coarse particles",
     [](ex::TimedProfile& s) -> double& { return s.segregation.com_coarse; }},
    {"series/segregation_index", "1", "2 (COM_c - COM_f) / H; +1 coarse on top",
     [](ex::TimedProfile& s) -> double& { return s.segregation.index; }},
    {"series/segregation_index_normalized", "1", "segregation index / its start-of-flow value",
     [](ex::TimedProfile& s) -> double& { return s.segregation.index_normalized; }},
};

constexpr EnergyField kEnergyFields[] = {
    {"time", "nominal flow time of the sample, k * kinetic_energy_every",
     [](const ex::KineticEnergySample& e) { return e.time; }},
    {"translational", "sum of m |v|^2 / 2 over mobile particles",
     [](const ex::KineticEnergySample& e) { return e.translational; }},
    {"rotational", "sum of I |w|^2 / 2 over mobile particles, I = 2 m r^2 / 5",
     [](const ex::KineticEnergySample& e) { return e.rotational; }},
    {"total", "translational + rotational",
     [](const ex::KineticEnergySample& e) { return e.total(); }},
};

}  // namespace

std::span<const ProfileField> profile_fields() {
  return kProfileFields;
}
std::span<const ScalarField> sample_scalars() {
  return kSampleScalars;
}
std::span<const EnergyField> energy_fields() {
  return kEnergyFields;
}

std::vector<Column> profile_columns(const ex::ZGrid& g, const ex::ZGrid& vg) {
  std::vector<Column> c;
  c.push_back({"profiles/step", Kind::u64, 0, "1", "engine step of the sample", ""});
  for (const auto& f : profile_fields()) {
    c.push_back({std::string("profiles/") + f.name, Kind::f64,
                 f.on_variance_grid ? vg.count : g.count, f.units, f.description,
                 f.on_variance_grid ? "/grid/zv" : "/grid/z"});
  }
  for (const auto& f : sample_scalars())
    c.push_back({f.path, Kind::f64, 0, f.units, f.description, ""});
  return c;
}

std::vector<Column> energy_columns() {
  std::vector<Column> c;
  c.push_back({"kinetic_energy/step", Kind::u64, 0, "1", "engine step of the sample", ""});
  for (const auto& f : energy_fields()) {
    const bool is_time = std::strcmp(f.name, "time") == 0;
    c.push_back({std::string("kinetic_energy/") + f.name, Kind::f64, 0,
                 is_time ? "sqrt(d/g)" : kEnergyUnit, f.description, ""});
  }
  return c;
}

hid_t mem_type(Kind k) {
  return k == Kind::u64 ? H5T_NATIVE_UINT64 : H5T_NATIVE_DOUBLE;
}
hid_t file_type(Kind k) {
  return k == Kind::u64 ? H5T_STD_U64LE : H5T_IEEE_F64LE;
}

void write_meta(hid_t file, const ProfilesMeta& m) {
  set_attr(file, "format", kFormat);
  set_attr_u64(file, "format_version", kFormatVersion);
  set_attr(file, "run_id", m.run_id);
  set_attr(file, "manifest", m.manifest);
  set_attr(file, "code_version", m.code_version);
  if (!m.parent_run.empty()) {
    set_attr(file, "parent_run", m.parent_run);
    set_attr_u64(file, "parent_step", m.parent_step);
  }
  set_attr(file, "alpha", m.alpha);
  set_attr(file, "coarse_mass_fraction", m.coarse_mass_fraction);
  set_attr(file, "angle_deg", m.angle_deg);
  set_attr(file, "phi0", m.phi0);
  set_attr(file, "box_lx", m.box_lx);
  set_attr(file, "box_ly", m.box_ly);
  set_attr(file, "dt", m.dt);
  set_attr(file, "profile_every", m.profile_every);
  set_attr(file, "kinetic_energy_every", m.kinetic_energy_every);
  set_attr(file, "average_window", m.average_window);
  set_attr_u64(file, "flow_start_step", m.flow_start_step);
  set_attr(file, "z_min", m.grid.z_min);
  set_attr(file, "z_max", m.grid.z_max);
  set_attr(file, "bin_width", m.grid.bin_width);
  set_attr(file, "variance_bin_width", m.grid.variance_bin_width);
  set_attr_u64(file, "include_frozen", m.grid.include_frozen ? 1 : 0);
  set_attr(file, "length_unit", "d (mean fine-particle diameter)");
  set_attr(file, "time_unit", "sqrt(d/g)");
  set_attr(file, "velocity_unit", "sqrt(g d)");
  set_attr(file, "mass_unit",
           "rho d^3 (density rho = 1; a fine sphere of diameter d has mass pi/6)");
  set_attr(file, "energy_unit", "rho g d^4 (the mass unit rho d^3 times g d)");
  set_attr(file, "angle_unit", "degree");
  set_attr(file, "binning",
           "each particle adds the exact volume of its slab within a bin, divided by bin "
           "width x box area (the cross-section pi (r^2 - (z - z_i)^2) integrated over the "
           "bin); velocities weighted by the same volumes");
  set_attr(file, "frozen_base",
           m.grid.include_frozen ? "included in profiles; excluded from COM and kinetic energy"
                                 : "excluded from profiles, COM, H and kinetic energy");
}

ProfilesMeta read_meta(hid_t file) {
  if (get_attr_string(file, "format") != kFormat) {
    throw ProfilesError("not a chute profiles file (format attribute)");
  }
  const std::uint64_t version = get_attr_u64(file, "format_version");
  if (version < 1 || version > kFormatVersion) {
    throw ProfilesError("unsupported chute profiles format_version");
  }
  ProfilesMeta m;
  m.run_id = get_attr_string(file, "run_id");
  if (version >= 2) {
    m.manifest = get_attr_string(file, "manifest");
    m.code_version = get_attr_string(file, "code_version");
    if (has_attr(file, "parent_run")) {
      m.parent_run = get_attr_string(file, "parent_run");
      m.parent_step = get_attr_u64(file, "parent_step");
    }
  }
  m.alpha = get_attr_double(file, "alpha");
  m.coarse_mass_fraction = get_attr_double(file, "coarse_mass_fraction");
  m.angle_deg = get_attr_double(file, "angle_deg");
  m.phi0 = get_attr_double(file, "phi0");
  m.box_lx = get_attr_double(file, "box_lx");
  m.box_ly = get_attr_double(file, "box_ly");
  m.dt = get_attr_double(file, "dt");
  m.profile_every = get_attr_double(file, "profile_every");
  m.kinetic_energy_every = get_attr_double(file, "kinetic_energy_every");
  m.average_window = get_attr_double(file, "average_window");
  // Added after the first files were written; those started their flow at step 0 as far
  // as anyone recorded.
  if (has_attr(file, "flow_start_step")) m.flow_start_step = get_attr_u64(file, "flow_start_step");
  m.grid.z_min = get_attr_double(file, "z_min");
  m.grid.z_max = get_attr_double(file, "z_max");
  m.grid.bin_width = get_attr_double(file, "bin_width");
  m.grid.variance_bin_width = get_attr_double(file, "variance_bin_width");
  m.grid.include_frozen = get_attr_u64(file, "include_frozen") != 0;
  return m;
}

}  // namespace chute::storage::h5
