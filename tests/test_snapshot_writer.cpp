// Snapshots: the LAMMPS dump and extended XYZ text parse back to the exact particle data,
// in id order, and the zstd file decompresses to the same text.
#include <catch2/catch.hpp>

#include <unistd.h>
#include <zstd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "storage/snapshot_writer.hpp"

using namespace chute;
namespace fs = std::filesystem;

namespace {

// Values that need all 17 digits, in an order that is not the id order.
core::Particles particles() {
  core::Particles p;
  p.add(7, core::Species::coarse, false, 1.0 / 3.0, core::sphere_mass(1.0 / 3.0),
        {0.1, 2.0 / 3.0, 1e-300});
  p.add(2, core::Species::fine, true, 0.5, core::sphere_mass(0.5), {9.999999999999998, 0.0, -0.25});
  p.add(4, core::Species::fine, false, 0.47, core::sphere_mass(0.47), {3.14159, 4.5, 12.0});
  p.velocity[0] = {1.0 / 7.0, -2.5e-17, 123456789.125};
  p.velocity[2] = {-0.1, 0.2, -0.3};
  p.angular_velocity[0] = {0.0, std::sqrt(2.0), -1.0};
  p.image_x[0] = -3;
  p.image_y[2] = 12;
  return p;
}

const core::Box kBox{10.0, 5.5};

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

std::vector<std::string> words(const std::string& line) {
  std::istringstream in(line);
  return {std::istream_iterator<std::string>(in), std::istream_iterator<std::string>()};
}

double number(const std::string& s) {
  return std::strtod(s.c_str(), nullptr);
}

// Index of particle `id` in particles().
std::size_t index_of(const core::Particles& p, std::uint64_t id) {
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.id[i] == id) return i;
  }
  FAIL("no particle " << id);
  return 0;
}

}  // namespace

TEST_CASE("a LAMMPS dump parses back to the exact particles", "[observables][snapshot_writer]") {
  const core::Particles p = particles();
  const std::string text = storage::format_snapshot(p, kBox, 123456, 6.17, {});
  const auto all = lines(text);
  REQUIRE(all.size() == 2 + 9 + 3);
  // The flow time heads the dump, as LAMMPS writes it with `dump_modify time yes`.
  CHECK(all[0] == "ITEM: TIME");
  CHECK(number(all[1]) == 6.17);  // full precision: the same bits back
  const std::vector<std::string> l(all.begin() + 2, all.end());
  CHECK(l[0] == "ITEM: TIMESTEP");
  CHECK(l[1] == "123456");
  CHECK(l[2] == "ITEM: NUMBER OF ATOMS");
  CHECK(l[3] == "3");
  CHECK(l[4] == "ITEM: BOX BOUNDS pp pp ff");
  CHECK(words(l[5]) == std::vector<std::string>{"0", "10"});
  CHECK(words(l[6]) == std::vector<std::string>{"0", "5.5"});
  // z from the lowest particle surface (frozen id 2: -0.25 - 0.5) to the highest.
  CHECK(number(words(l[7])[0]) == -0.75);
  CHECK(number(words(l[7])[1]) == 12.0 + 0.47);
  const auto header = words(l[8]);
  const std::vector<std::string> columns = {
      "ITEM:", "ATOMS", "id", "type", "species", "frozen", "radius", "mass", "x", "y",
      "z",     "vx",    "vy", "vz",   "omegax",  "omegay", "omegaz", "ix",   "iy"};
  REQUIRE(header == columns);
  std::uint64_t previous = 0;
  for (int row = 0; row < 3; ++row) {
    const auto w = words(l[9 + row]);
    REQUIRE(w.size() == columns.size() - 2);
    const std::uint64_t id = std::stoull(w[0]);
    CHECK(id > previous);  // id order
    previous = id;
    const std::size_t i = index_of(p, id);
    const int species = static_cast<int>(p.species[i]);
    CHECK(std::stoi(w[1]) == 1 + species + 2 * p.frozen[i]);
    CHECK(std::stoi(w[2]) == species);
    CHECK(std::stoi(w[3]) == p.frozen[i]);
    CHECK(number(w[4]) == p.radius[i]);
    CHECK(number(w[5]) == p.mass[i]);
    for (int c = 0; c < 3; ++c) {
      CHECK(number(w[6 + c]) == p.position[i][c]);  // bit-exact with 17 digits
      CHECK(number(w[9 + c]) == p.velocity[i][c]);
      CHECK(number(w[12 + c]) == p.angular_velocity[i][c]);
    }
    CHECK(std::stoi(w[15]) == p.image_x[i]);
    CHECK(std::stoi(w[16]) == p.image_y[i]);
  }
  // Without the base: the frozen particle is gone.
  storage::SnapshotOptions mobile;
  mobile.include_frozen = false;
  const auto lm = lines(storage::format_snapshot(p, kBox, 1, 0.0, mobile));
  CHECK(lm[5] == "2");
  CHECK(lm.size() == 2 + 9 + 2);
}

TEST_CASE("an extended XYZ snapshot parses back to the exact particles",
          "[observables][snapshot_writer]") {
  const core::Particles p = particles();
  storage::SnapshotOptions o;
  o.format = storage::SnapshotFormat::extended_xyz;
  const auto l = lines(storage::format_snapshot(p, kBox, 99, 0.1 + 0.2, o));
  REQUIRE(l.size() == 2 + 3);
  CHECK(l[0] == "3");
  const std::string& c = l[1];
  // Lattice: the box, with height from the lowest to the highest particle surface.
  const auto lat_at = c.find("Lattice=\"");
  REQUIRE(lat_at != std::string::npos);
  const auto lattice = words(c.substr(lat_at + 9, c.find('"', lat_at + 9) - lat_at - 9));
  REQUIRE(lattice.size() == 9);
  CHECK(number(lattice[0]) == 10.0);
  CHECK(number(lattice[4]) == 5.5);
  CHECK(number(lattice[8]) == (12.0 + 0.47) - (-0.25 - 0.5));
  CHECK(number(lattice[1]) == 0.0);
  CHECK(c.find("Origin=\"0 0 -0.75\"") != std::string::npos);
  CHECK(c.find("pbc=\"T T F\"") != std::string::npos);
  CHECK(c.find("Time=0.30000000000000004") != std::string::npos);
  CHECK(c.find("Timestep=99") != std::string::npos);
  CHECK(c.find("Properties=id:I:1:species:I:1:radius:R:1:pos:R:3:velo:R:3:omega:R:3:mass:R:1:"
               "frozen:I:1") != std::string::npos);
  CHECK(c.ends_with("frozen:I:1"));  // and no competing "type" column after it
  std::uint64_t previous = 0;
  for (int row = 0; row < 3; ++row) {
    const auto w = words(l[2 + row]);
    REQUIRE(w.size() == 14);
    const std::uint64_t id = std::stoull(w[0]);
    CHECK(id > previous);
    previous = id;
    const std::size_t i = index_of(p, id);
    CHECK(std::stoi(w[1]) == static_cast<int>(p.species[i]));
    CHECK(number(w[2]) == p.radius[i]);
    for (int k = 0; k < 3; ++k) {
      CHECK(number(w[3 + k]) == p.position[i][k]);
      CHECK(number(w[6 + k]) == p.velocity[i][k]);
      CHECK(number(w[9 + k]) == p.angular_velocity[i][k]);
    }
    CHECK(number(w[12]) == p.mass[i]);
    CHECK(std::stoi(w[13]) == p.frozen[i]);
  }
}

TEST_CASE("snapshot files, plain and zstd-compressed", "[observables][snapshot_writer]") {
  const core::Particles p = particles();
  // Private to this process: test cases and other checkouts may run in parallel.
  const fs::path dir =
      fs::temp_directory_path() / ("chute_test_snapshots." + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (auto format :
       {storage::SnapshotFormat::lammps_dump, storage::SnapshotFormat::extended_xyz}) {
    for (bool compress : {false, true}) {
      storage::SnapshotOptions o;
      o.format = format;
      o.compress = compress;
      const fs::path path = dir / storage::snapshot_file_name(42, o);
      storage::write_snapshot(path, p, kBox, 42, 2.1, o);
      for (const auto& entry : fs::directory_iterator(dir)) {
        CHECK_FALSE(entry.path().filename().string().starts_with(".tmp-"));  // no leftovers
      }
      std::ifstream f(path, std::ios::binary);
      std::string bytes{std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
      std::string text = bytes;
      if (compress) {
        const unsigned long long size = ZSTD_getFrameContentSize(bytes.data(), bytes.size());
        REQUIRE(size != ZSTD_CONTENTSIZE_ERROR);
        REQUIRE(size != ZSTD_CONTENTSIZE_UNKNOWN);
        text.assign(size, '\0');
        const std::size_t n = ZSTD_decompress(text.data(), text.size(), bytes.data(), bytes.size());
        REQUIRE(ZSTD_isError(n) == 0);
        CHECK(n == size);
      }
      CHECK(text == storage::format_snapshot(p, kBox, 42, 2.1, o));
    }
  }
  storage::SnapshotOptions o;
  CHECK(storage::snapshot_file_name(42, o) == "snapshot.000000000042.dump");
  o.format = storage::parse_snapshot_format("xyz");
  o.compress = true;
  CHECK(storage::snapshot_file_name(7, o) == "snapshot.000000000007.xyz.zst");
  CHECK(storage::parse_snapshot_format("dump") == storage::SnapshotFormat::lammps_dump);
  CHECK_THROWS_AS(storage::parse_snapshot_format("pdb"), std::invalid_argument);
  fs::remove_all(dir);
}
