// The particle field table (core/particle_fields.hpp): it names every field of Particles,
// permute and add move every field, and each codec carries exactly the fields it claims.
#include <catch2/catch.hpp>

#include <capnp/schema.h>

#include <bit>
#include <cstring>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "core/byte_pack.hpp"
#include "core/digest.hpp"
#include "core/particle_fields.hpp"
#include "core/particle_records.hpp"
#include "storage/checkpoint.capnp.h"
#include "storage/checkpoint.hpp"
#include "storage/lammps_data.hpp"
#include "storage/snapshot_writer.hpp"
#include "support/storage_fixtures.hpp"

using namespace chute;
using chute::test::varied_state;

namespace {

template <class F>
using value_of = typename std::remove_cvref_t<F>::value_type;

// Equal bit for bit (a NaN payload, the sign of a zero count).
bool same_bits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}
bool same_bits(const core::Vec3& a, const core::Vec3& b) {
  return same_bits(a.x(), b.x()) && same_bits(a.y(), b.y()) && same_bits(a.z(), b.z());
}
template <class T>
bool same_bits(const T& a, const T& b) {
  return a == b;
}

// Field f of particle k in a and particle j in b are the same bits.
template <class F>
bool same_field(const F& f, const core::Particles& a, std::size_t k, const core::Particles& b,
                std::size_t j) {
  return same_bits(f.of(a)[k], f.of(b)[j]);
}

// A state every codec can hold: finite (a data file refuses nan and inf), positions in
// the box, and distinct values in every field.
core::State finite_state(std::size_t n) {
  core::State s = varied_state(n, 7);
  auto& p = s.particles;
  p.velocity[0] = {-0.0, 0.25, 1.5};
  p.angular_velocity[0].x() = 0.125;
  return s;
}

// Changes field f of particle k to a different value of its type.
template <class F>
void change(const F& f, core::Particles& p, std::size_t k) {
  using T = value_of<F>;
  auto& v = f.of(p)[k];
  if constexpr (std::is_same_v<T, core::Vec3>) {
    v.y() += 1.0;
  } else if constexpr (std::is_same_v<T, core::Species>) {
    v = v == core::Species::fine ? core::Species::coarse : core::Species::fine;
  } else if constexpr (std::is_same_v<T, std::uint8_t>) {
    v = v ? 0 : 1;
  } else {
    v = v + 1;
  }
}

}  // namespace

TEST_CASE("particle fields: the table names every field of Particles once, with a unit") {
  CHECK(core::kParticleFieldCount == 12);
  std::set<std::string_view> names;
  std::set<std::ptrdiff_t> offsets;
  core::Particles p;
  core::for_each_field([&](const auto& f) {
    INFO(f.name);
    CHECK(names.insert(f.name).second);
    CHECK(!f.unit.empty());
    offsets.insert(reinterpret_cast<const char*>(&f.of(p)) - reinterpret_cast<const char*>(&p));
    // every field reaches another rank, in one kind of record or another
    CHECK(f.carried_by(core::codec::migrant));
    // a codec that names its fields names every field it carries, and no other
    CHECK(f.carried_by(core::codec::checkpoint) == !f.checkpoint.empty());
    CHECK(f.carried_by(core::codec::dump) == !f.dump.empty());
    CHECK(f.carried_by(core::codec::xyz) == !f.xyz.empty());
    CHECK(f.carried_by(core::codec::xyz) == (f.xyz_column >= 0));
    CHECK(f.carried_by(core::codec::lammps_data) == (f.lammps != core::LammpsColumn::none));
  });
  CHECK(names.size() == core::kParticleFieldCount);
  CHECK(offsets.size() == core::kParticleFieldCount);  // twelve different members
}

TEST_CASE("particle fields: the checkpoint schema's particle lists are the table's, in order") {
  // The encoder allocates the lists in table order: with the schema's ordinals in the same
  // order, the message is the one the generated setters wrote (the pinned address).
  const auto fields = capnp::Schema::from<storage::schema::Particles>().getFields();
  std::map<std::string, unsigned> ordinal;
  for (auto f : fields) ordinal[f.getProto().getName().cStr()] = f.getIndex();
  CHECK(ordinal.size() == core::field_count_of<core::codec::checkpoint>());
  unsigned expected = 0;
  core::for_each_field_of<core::codec::checkpoint>([&](const auto& f) {
    INFO(f.name);
    const auto it = ordinal.find(std::string(f.checkpoint));
    REQUIRE(it != ordinal.end());
    CHECK(it->second == expected++);
  });
}

TEST_CASE("particle fields: add grows every array, permute moves every field") {
  const core::State s = varied_state(40, 3);
  const core::Particles& before = s.particles;
  std::vector<std::size_t> order(before.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = (7 * k + 3) % order.size();
  core::Particles after = before;
  after.permute(order);
  core::for_each_field([&](const auto& f) {
    INFO(f.name);
    REQUIRE(f.of(after).size() == before.size());
    for (std::size_t k = 0; k < order.size(); ++k)
      REQUIRE(same_field(f, after, k, before, order[k]));
  });

  core::Particles grown = before;
  grown.reserve(before.size() + 1);
  grown.add(999, core::Species::coarse, true, 0.5, 2.0, {1, 2, 3});
  core::for_each_field([&](const auto& f) {
    INFO(f.name);
    CHECK(f.of(grown).size() == before.size() + 1);
  });
}

TEST_CASE("particle fields: the digest covers exactly the fields the table gives it") {
  const core::State s = finite_state(20);
  const core::Digest base = core::state_digest(s);
  core::for_each_field([&](const auto& f) {
    if (f.name == "id") return;  // a new id may reorder the state; covered below
    INFO(f.name);
    core::State t = s;
    change(f, t.particles, 5);
    CHECK((core::state_digest(t) != base) == f.carried_by(core::codec::digest));
  });
  core::State t = s;
  t.particles.id.back() += 1;  // stays the largest
  CHECK(core::state_digest(t) != base);
}

TEST_CASE("particle fields: each MPI record carries exactly its fields, bit for bit") {
  const core::State s = varied_state(10, 5);
  const core::Particles& p = s.particles;
  for (const auto what : {core::Record::ghost, core::Record::owned}) {
    const unsigned c =
        what == core::Record::ghost ? core::codec::ghost_record : core::codec::migrant;
    const std::size_t bytes = what == core::Record::ghost
                                  ? core::record_bytes_of<core::codec::ghost_record>()
                                  : core::record_bytes_of<core::codec::migrant>();
    core::BytePacker out;
    for (std::size_t k = 0; k < p.size(); ++k) core::pack_particle(out, p, k, what);
    CHECK(out.str().size() == bytes * p.size());
    core::Particles back;
    core::ByteReader in(out.str());
    for (std::size_t k = 0; k < p.size(); ++k) core::unpack_particle(in, back, what);
    CHECK(in.done());
    core::for_each_field([&](const auto& f) {
      INFO(f.name << (what == core::Record::ghost ? " (ghost)" : " (migrant)"));
      REQUIRE(f.of(back).size() == p.size());
      for (std::size_t k = 0; k < p.size(); ++k) {
        if (f.carried_by(c)) {
          REQUIRE(same_field(f, back, k, p, k));
        } else {
          REQUIRE(same_bits(f.of(back)[k], core::zero_of(f)));
        }
      }
    });
  }
  // a step's ghost update: position, velocity and spin, 9 doubles
  CHECK(core::record_bytes_of<core::codec::ghost_update>() == 9 * sizeof(double));
  CHECK(core::record_bytes_of<core::codec::ghost_record>() == 8 + 1 + 1 + 8 + 8 + 3 * 24);
}

TEST_CASE("particle fields: the checkpoint round-trips every field it carries") {
  const core::State s = varied_state(25, 11);
  const auto bytes = storage::encode_checkpoint({s, 0});
  const core::State back = storage::decode_checkpoint(bytes.view()).state;
  core::for_each_field([&](const auto& f) {
    INFO(f.name);
    REQUIRE(f.carried_by(core::codec::checkpoint));  // the checkpoint holds the whole state
    REQUIRE(f.of(back.particles).size() == s.particles.size());
    for (std::size_t k = 0; k < s.particles.size(); ++k)
      REQUIRE(same_field(f, back.particles, k, s.particles, k));
  });
}

TEST_CASE("particle fields: a LAMMPS data file round-trips every field it carries") {
  const core::State s = finite_state(30);
  const std::string text = storage::lammps_data_text(s, "fields");
  const core::State back = storage::parse_lammps_data(text, "fields.data", storage::TypeMap{});
  core::for_each_field([&](const auto& f) {
    INFO(f.name);
    REQUIRE(f.of(back.particles).size() == s.particles.size());
    for (std::size_t k = 0; k < s.particles.size(); ++k) {
      if (f.carried_by(core::codec::lammps_data)) {
        REQUIRE(same_field(f, back.particles, k, s.particles, k));
      } else {
        REQUIRE(same_bits(f.of(back.particles)[k], core::zero_of(f)));
      }
    }
  });
}

namespace {

// The rows of a snapshot's particle lines, as words.
std::vector<std::vector<std::string>> rows(const std::string& text, std::size_t skip,
                                           std::size_t count) {
  std::istringstream in(text);
  std::string line;
  for (std::size_t k = 0; k < skip; ++k) std::getline(in, line);
  std::vector<std::vector<std::string>> out;
  for (std::size_t k = 0; k < count && std::getline(in, line); ++k) {
    std::istringstream words(line);
    out.emplace_back();
    for (std::string w; words >> w;) out.back().push_back(w);
  }
  return out;
}

// Field f of particle k read back from its columns starting at `at`.
template <class F>
bool column_holds(const F& f, const core::Particles& p, std::size_t k,
                  const std::vector<std::string>& row, std::size_t at) {
  using T = value_of<F>;
  const auto& v = f.of(p)[k];
  if constexpr (std::is_same_v<T, core::Vec3>) {
    for (int c = 0; c < 3; ++c)
      if (!same_bits(std::stod(row.at(at + c)), v[c])) return false;
    return true;
  } else if constexpr (std::is_same_v<T, double>) {
    return same_bits(std::stod(row.at(at)), v);
  } else {
    return std::stoll(row.at(at)) == static_cast<long long>(v);
  }
}

}  // namespace

TEST_CASE("particle fields: the snapshots write every field they carry, where they say") {
  const core::State s = finite_state(12);
  const core::Particles& p = s.particles;  // in id order already
  storage::SnapshotOptions dump;
  const std::string d = storage::format_snapshot(p, s.box, s.step, 1.5, dump);
  // ITEM lines: TIME, value, TIMESTEP, value, NUMBER, value, BOX, 3 bounds, ATOMS
  const auto drows = rows(d, 11, p.size());
  REQUIRE(drows.size() == p.size());
  {
    std::size_t at = 0;
    core::for_each_field_of<core::codec::dump>([&](const auto& f) {
      INFO(f.name << " (dump)");
      for (std::size_t k = 0; k < p.size(); ++k) REQUIRE(column_holds(f, p, k, drows[k], at));
      at += core::Stored<value_of<decltype(f)>>::components;
      if (f.name == core::kDumpTypeColumnAfter) ++at;
    });
    CHECK(drows[0].size() == at);
  }

  storage::SnapshotOptions xyz;
  xyz.format = storage::SnapshotFormat::extended_xyz;
  const std::string x = storage::format_snapshot(p, s.box, s.step, 1.5, xyz);
  const auto xrows = rows(x, 2, p.size());
  REQUIRE(xrows.size() == p.size());
  // where each column starts: the XYZ fields in their xyz_column order
  std::vector<std::size_t> width(core::field_count_of<core::codec::xyz>());
  core::for_each_field_of<core::codec::xyz>([&](const auto& f) {
    width[f.xyz_column] = core::Stored<value_of<decltype(f)>>::components;
  });
  core::for_each_field_of<core::codec::xyz>([&](const auto& f) {
    INFO(f.name << " (xyz)");
    std::size_t at = 0;
    for (int c = 0; c < f.xyz_column; ++c) at += width[c];
    for (std::size_t k = 0; k < p.size(); ++k) REQUIRE(column_holds(f, p, k, xrows[k], at));
  });
}
