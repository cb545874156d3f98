// The one list of a particle's fields, and which codec carries which.
//
// core::Particles is a structure of arrays. Every piece of code that handles "all of a
// particle" (permute, reserve, the digest, the MPI records, the checkpoint, the LAMMPS data
// file, the snapshots) walks this table instead of naming the arrays itself, so a new field
// is one line here plus, where a file format names it, that format's spelling (the schema
// field, the column). The static_assert below refuses a member of Particles that is not in
// the table.
//
// The bytes are fixed: the digest, the checkpoint (and with it every object address), the
// MPI records and the text files are what they were before the table existed. Each codec
// visits its fields in table order, and the table order is the member order of Particles,
// which is the order every one of those formats was written in. The one format whose order
// is not the table's (extended XYZ) says so in its own column (`xyz_column`). Reordering the
// table moves bytes: the golden-digest and pinned-checkpoint tests say so at once.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include "core/state.hpp"

namespace chute::core {

// The codecs, as bits of Field::codecs.
namespace codec {
inline constexpr unsigned digest = 1u << 0;        // core/digest.cpp, state_digest
inline constexpr unsigned ghost_record = 1u << 1;  // a ghost sent at a rebuild (particle_records)
inline constexpr unsigned ghost_update = 1u << 2;  // a step's ghost update (simulation_ranks.cpp)
inline constexpr unsigned migrant = 1u << 3;       // a particle changing owner; pack_state too
inline constexpr unsigned checkpoint = 1u << 4;    // storage/checkpoint.cpp (checkpoint.capnp)
inline constexpr unsigned lammps_data = 1u << 5;   // storage/lammps_data.cpp, read and written
inline constexpr unsigned dump = 1u << 6;          // snapshot, LAMMPS dump custom text
inline constexpr unsigned xyz = 1u << 7;           // snapshot, extended XYZ
inline constexpr unsigned all = (1u << 8) - 1;
}  // namespace codec

// Where a field stands in a LAMMPS data file (atom_style sphere). The file's columns are
// LAMMPS's: "Atoms" lines are `id type diameter density x y z ix iy iz`, "Velocities" lines
// `id vx vy vz wx wy wz`. Within a section the fields come in table order; what is not a
// plain copy of the value is named here, and the reader and writer implement exactly these.
enum class LammpsColumn : std::uint8_t {
  none,         // not in a data file
  id_plus_one,  // first column of both sections: LAMMPS ids start at 1, Chute's at 0
  type,         // the type column, with the next field: 1 + species + 2 * frozen
  in_type,      // no column of its own: folded into the type column by the field before
  diameter,     // 2 r
  density,      // m / sphere_mass(r): Chute's particles are density 1, written as "1"
  atoms,        // the value itself, in the Atoms section (x y z; ix; iy)
  velocities,   // the value itself, in the Velocities section
};

// One field of Particles. T is the element type of its array.
template <class T>
struct Field {
  using value_type = T;
  std::string_view name;              // the member's name, also in messages
  std::vector<T> Particles::*member;  // the array
  std::string_view unit;              // d, ρd³, √(gd), ... (README, Physics: units)
  unsigned codecs = 0;                // which codecs carry it (codec::...)
  std::string_view checkpoint = {};   // its field in struct Particles of checkpoint.capnp
  LammpsColumn lammps = LammpsColumn::none;
  // a plain data-file column's name per component, as the reader's messages say it
  std::array<std::string_view, 3> lammps_names = {};
  std::string_view dump = {};  // its column names in a LAMMPS dump snapshot
  std::string_view xyz = {};   // its property name in extended XYZ ...
  int xyz_column = -1;         // ... and where it stands there: XYZ's order is not the table's

  constexpr bool carried_by(unsigned c) const { return (codecs & c) != 0; }
  std::vector<T>& of(Particles& p) const { return p.*member; }
  const std::vector<T>& of(const Particles& p) const { return p.*member; }
};

// How a value travels in the binary codecs: Vec3 as 3 doubles x, y, z; Species as its
// uint8; everything else as itself.
template <class T>
struct Stored {
  using type = T;
  static constexpr std::size_t components = 1;
};
template <>
struct Stored<Vec3> {
  using type = double;
  static constexpr std::size_t components = 3;
};
template <>
struct Stored<Species> {
  using type = std::underlying_type_t<Species>;
  static constexpr std::size_t components = 1;
};

// The value of a fresh particle's field: zero (a ghost's force, a new particle's velocity).
template <class T>
T zero_of(const Field<T>&) {
  if constexpr (std::is_same_v<T, Vec3>) {
    return Vec3::Zero();
  } else {
    return T{};
  }
}

// clang-format off
inline constexpr std::tuple kParticleFields{
  Field<std::uint64_t>{.name = "id", .member = &Particles::id, .unit = "1",
      .codecs = codec::all & ~codec::ghost_update,  // a ghost keeps its index between rebuilds
      .checkpoint = "id", .lammps = LammpsColumn::id_plus_one,
      .dump = "id", .xyz = "id", .xyz_column = 0},
  Field<Species>{.name = "species", .member = &Particles::species, .unit = "1",
      .codecs = codec::ghost_record | codec::migrant | codec::checkpoint | codec::lammps_data |
                codec::dump | codec::xyz,
      .checkpoint = "species", .lammps = LammpsColumn::type,
      .dump = "species", .xyz = "species", .xyz_column = 1},
  // 1: never integrated (base particles), still a full contact partner
  Field<std::uint8_t>{.name = "frozen", .member = &Particles::frozen, .unit = "1",
      .codecs = codec::ghost_record | codec::migrant | codec::checkpoint | codec::lammps_data |
                codec::dump | codec::xyz,
      .checkpoint = "frozen", .lammps = LammpsColumn::in_type,
      .dump = "frozen", .xyz = "frozen", .xyz_column = 7},
  Field<double>{.name = "radius", .member = &Particles::radius, .unit = "d",
      .codecs = codec::ghost_record | codec::migrant | codec::checkpoint | codec::lammps_data |
                codec::dump | codec::xyz,
      .checkpoint = "radius", .lammps = LammpsColumn::diameter,
      .dump = "radius", .xyz = "radius", .xyz_column = 2},
  Field<double>{.name = "mass", .member = &Particles::mass, .unit = "ρd³",
      .codecs = codec::ghost_record | codec::migrant | codec::checkpoint | codec::lammps_data |
                codec::dump | codec::xyz,
      .checkpoint = "mass", .lammps = LammpsColumn::density,
      .dump = "mass", .xyz = "mass", .xyz_column = 6},
  // wrapped into the box in x and y
  Field<Vec3>{.name = "position", .member = &Particles::position, .unit = "d",
      .codecs = codec::all,
      .checkpoint = "position", .lammps = LammpsColumn::atoms, .lammps_names = {"x", "y", "z"},
      .dump = "x y z", .xyz = "pos", .xyz_column = 3},
  Field<Vec3>{.name = "velocity", .member = &Particles::velocity, .unit = "√(gd)",
      .codecs = codec::all,
      .checkpoint = "velocity", .lammps = LammpsColumn::velocities,
      .lammps_names = {"vx", "vy", "vz"},
      .dump = "vx vy vz", .xyz = "velo", .xyz_column = 4},
  Field<Vec3>{.name = "angular_velocity", .member = &Particles::angular_velocity,
      .unit = "√(g/d)", .codecs = codec::all,
      .checkpoint = "angularVelocity", .lammps = LammpsColumn::velocities,
      .lammps_names = {"wx", "wy", "wz"},
      .dump = "omegax omegay omegaz", .xyz = "omega", .xyz_column = 5},
  // Force and torque are what the last force evaluation left. A data file and a snapshot
  // do without them (LAMMPS evaluates forces in its setup, as a run from a data file does);
  // a ghost's are never read (the gather adds to owned particles only).
  Field<Vec3>{.name = "force", .member = &Particles::force, .unit = "ρgd³",
      .codecs = codec::digest | codec::migrant | codec::checkpoint,
      .checkpoint = "force"},
  Field<Vec3>{.name = "torque", .member = &Particles::torque, .unit = "ρgd⁴",
      .codecs = codec::digest | codec::migrant | codec::checkpoint,
      .checkpoint = "torque"},
  // Periodic crossings, for unwrapped trajectories. Not in the digest (the README's rule:
  // the digest is the dynamics); not in XYZ, which OVITO unwraps itself.
  Field<std::int32_t>{.name = "image_x", .member = &Particles::image_x, .unit = "1",
      .codecs = codec::migrant | codec::checkpoint | codec::lammps_data | codec::dump,
      .checkpoint = "imageX", .lammps = LammpsColumn::atoms,
      .lammps_names = {"image flag ix"}, .dump = "ix"},
  Field<std::int32_t>{.name = "image_y", .member = &Particles::image_y, .unit = "1",
      .codecs = codec::migrant | codec::checkpoint | codec::lammps_data | codec::dump,
      .checkpoint = "imageY", .lammps = LammpsColumn::atoms,
      .lammps_names = {"image flag iy"}, .dump = "iy"},
};
// clang-format on

inline constexpr std::size_t kParticleFieldCount =
    std::tuple_size_v<std::remove_cv_t<decltype(kParticleFields)>>;

// Every array of Particles is in the table: a member added to the struct but not here
// changes its size and stops the build.
static_assert(sizeof(Particles) == kParticleFieldCount * sizeof(std::vector<double>),
              "a member of core::Particles is missing from kParticleFields");

// A particle that changes owner and a checkpoint carry all of it: a field left out of
// either would be lost across ranks or across a restart without any test noticing.
constexpr bool carried_by_every_field(unsigned c) {
  bool all = true;
  std::apply([&](const auto&... f) { ((all = all && f.carried_by(c)), ...); }, kParticleFields);
  return all;
}
static_assert(carried_by_every_field(codec::migrant), "a migrant must carry every field");
static_assert(carried_by_every_field(codec::checkpoint), "a checkpoint must carry every field");

// Columns of the text formats that are no field of their own, named here beside the table:
//  - a LAMMPS dump's `type` column (1 + species + 2 * frozen, OVITO's colouring) follows
//    the field named here;
//  - a LAMMPS data file's Atoms lines end with `iz`, always 0: z is not periodic.
inline constexpr std::string_view kDumpTypeColumnAfter = "id";
inline constexpr std::string_view kLammpsIzColumn = "0";

namespace detail {
template <class Fn, std::size_t... I>
constexpr void visit_fields(Fn& fn, std::index_sequence<I...>) {
  (fn(std::get<I>(kParticleFields)), ...);
}
template <unsigned C, std::size_t I, class Fn>
constexpr void visit_field_if_carried(Fn& fn) {
  constexpr auto& field = std::get<I>(kParticleFields);
  if constexpr (field.carried_by(C)) fn(field);
}
template <unsigned C, class Fn, std::size_t... I>
constexpr void visit_fields_of(Fn& fn, std::index_sequence<I...>) {
  (visit_field_if_carried<C, I>(fn), ...);
}
}  // namespace detail

// Calls fn(field) for every field, in table order.
template <class Fn>
constexpr void for_each_field(Fn&& fn) {
  detail::visit_fields(fn, std::make_index_sequence<kParticleFieldCount>{});
}

// Calls fn(field) for the fields that codec C carries, in table order. The choice is made
// at compile time, so a record's loop is as tight as a hand-written one.
template <unsigned C, class Fn>
constexpr void for_each_field_of(Fn&& fn) {
  detail::visit_fields_of<C>(fn, std::make_index_sequence<kParticleFieldCount>{});
}

// How many fields codec C carries, and the bytes of one particle's values in its records.
template <unsigned C>
constexpr std::size_t field_count_of() {
  std::size_t n = 0;
  for_each_field_of<C>([&](const auto&) { ++n; });
  return n;
}
template <unsigned C>
constexpr std::size_t record_bytes_of() {
  std::size_t n = 0;
  for_each_field_of<C>([&](const auto& f) {
    using T = typename std::remove_cvref_t<decltype(f)>::value_type;
    n += sizeof(typename Stored<T>::type) * Stored<T>::components;
  });
  return n;
}

// XYZ's columns are 0, 1, ... once each: the XYZ fields say where they stand, and no two
// stand in one place.
constexpr bool xyz_columns_are_a_permutation() {
  constexpr std::size_t n = field_count_of<codec::xyz>();
  bool ok = true;
  std::size_t seen[n] = {};
  for_each_field([&](const auto& f) {
    const bool in_xyz = f.carried_by(codec::xyz);
    if (in_xyz != (f.xyz_column >= 0)) ok = false;
    if (in_xyz && static_cast<std::size_t>(f.xyz_column) < n) {
      ++seen[f.xyz_column];
    } else if (in_xyz) {
      ok = false;
    }
  });
  for (std::size_t c = 0; c < n; ++c) ok = ok && seen[c] == 1;
  return ok;
}
static_assert(xyz_columns_are_a_permutation(), "the xyz_column entries must be 0..n-1, once each");

}  // namespace chute::core
