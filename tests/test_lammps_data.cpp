// LAMMPS data files, the generated in.chute, and the [initial] manifest section.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include "core/rng.hpp"
#include "core/sha256.hpp"
#include "core/simulation.hpp"
#include "experiments/chute_pile.hpp"
#include "experiments/chute_setup.hpp"
#include "provenance/manifest/build_info.hpp"
#include "provenance/manifest/canonical.hpp"
#include "provenance/manifest/manifest.hpp"
#include "storage/checkpoint.hpp"
#include "storage/lammps_data.hpp"
#include "storage/lammps_input.hpp"
#include "storage/run_store.hpp"
#include "support/storage_fixtures.hpp"

using namespace chute;
using Catch::Matchers::Contains;
using core::Vec3;

namespace {

// A small settled-and-flowing chute: the built pile with random velocities and spins,
// stepped long enough that particles cross the periodic boundary (nonzero image flags).
core::State flowing_state() {
  experiments::PileSpec spec;
  spec.length = 8.0;
  spec.width = 6.0;
  spec.resting_height = 3.0;
  spec.alpha = 1.5;
  experiments::Pile pile = experiments::build_pile(spec);
  auto& p = pile.state.particles;
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (p.frozen[k]) continue;
    auto u = [&](std::uint64_t c) {
      return core::uniform(-1, 1, 7, p.id[k], core::Purpose::test, c);
    };
    p.velocity[k] = Vec3(8.0 + u(0), u(1), u(2));
    p.angular_velocity[k] = Vec3(u(3), u(4), u(5));
  }
  core::SimulationParams sp;
  sp.gravity = experiments::chute_gravity(30.0);
  sp.wall_z = 0.0;
  core::Simulation sim(pile.state, sp);
  sim.evaluate_forces();
  sim.advance(2000);
  return sim.state();
}

void require_same_particles(const core::Particles& a, const core::Particles& b) {
  REQUIRE(a.size() == b.size());
  CHECK(a.id == b.id);
  CHECK(a.species == b.species);
  CHECK(a.frozen == b.frozen);
  CHECK(a.radius == b.radius);  // operator== on doubles: bitwise for finite values
  CHECK(a.mass == b.mass);
  CHECK(a.position == b.position);
  CHECK(a.velocity == b.velocity);
  CHECK(a.angular_velocity == b.angular_velocity);
  CHECK(a.image_x == b.image_x);
  CHECK(a.image_y == b.image_y);
}

// A minimal valid data file with two atoms; `atoms` replaces the Atoms body.
std::string small_file(const std::string& atoms =
                           "1 1 1.0 1.0 1.0 1.0 1.0\n"
                           "2 2 2.0 1.0 4.0 4.0 2.0\n",
                       const std::string& extra = "") {
  return "title line\n\n2 atoms\n4 atom types\n\n0 10 xlo xhi\n0 10 ylo yhi\n-2 20 zlo zhi\n\n"
         "Atoms # sphere\n\n" +
         atoms + extra;
}

std::string error_of(const std::string& text, const storage::TypeMap& types = {}) {
  try {
    storage::parse_lammps_data(text, "pile.data", types);
  } catch (const storage::LammpsDataError& e) {
    return e.what();
  }
  FAIL("accepted:\n" << text);
  return {};
}

}  // namespace

TEST_CASE("a Chute state survives a data file bit for bit", "[lammps]") {
  const core::State s = flowing_state();
  int crossed = 0;
  for (std::size_t k = 0; k < s.particles.size(); ++k) crossed += s.particles.image_x[k] != 0;
  REQUIRE(crossed > 0);  // the image flags are exercised

  const std::string text = storage::lammps_data_text(s, "round trip");
  const core::State back = storage::parse_lammps_data(text, "rt.data", {});
  require_same_particles(s.particles, back.particles);
  CHECK(back.box.lx == s.box.lx);
  CHECK(back.box.ly == s.box.ly);
  CHECK(back.step == 0);
  CHECK(back.pair_history.empty());  // contacts start fresh
  // and writing it again gives the same bytes
  CHECK(storage::lammps_data_text(back, "round trip") == text);

  // the same through a file, as `chute export-lammps` and a run start use it
  test::ScratchDir dir;
  storage::write_lammps_data(dir.path() / "state.data", s, "round trip");
  require_same_particles(s.particles,
                         storage::read_lammps_data(dir.path() / "state.data", {}).particles);
}

TEST_CASE("the data file uses LAMMPS ids, types and columns", "[lammps]") {
  core::State s;
  s.box = {10.0, 10.0};
  s.particles.add(0, core::Species::fine, false, 0.5, core::sphere_mass(0.5), Vec3(1, 2, 3));
  s.particles.add(1, core::Species::coarse, false, 1.0, core::sphere_mass(1.0), Vec3(4, 5, 6));
  s.particles.add(2, core::Species::fine, true, 0.5, core::sphere_mass(0.5), Vec3(7, 8, 0.5));
  s.particles.add(3, core::Species::coarse, true, 1.0, core::sphere_mass(1.0), Vec3(2, 2, 0));
  s.particles.velocity[0] = Vec3(0.1, -0.2, 0.3);
  s.particles.angular_velocity[0] = Vec3(-1.5, 2.5, 0.25);
  s.particles.image_x[1] = -2;
  const std::string t = storage::lammps_data_text(s, "columns");
  CHECK_THAT(t, Contains("\n4 atoms\n4 atom types\n"));
  CHECK_THAT(t, Contains("\n0 10 xlo xhi\n0 10 ylo yhi\n"));
  CHECK_THAT(t, Contains("\nAtoms # sphere\n\n1 1 1 1 1 2 3 0 0 0\n2 2 2 1 4 5 6 -2 0 0\n"
                         "3 3 1 1 7 8 0.5 0 0 0\n4 4 2 1 2 2 0 0 0 0\n"));
  CHECK_THAT(t, Contains("\nVelocities\n\n1 0.10000000000000001 -0.20000000000000001 "
                         "0.29999999999999999 -1.5 2.5 0.25\n"));
  CHECK(storage::lammps_type(core::Species::coarse, true) == 4);
  CHECK(storage::frozen_ids(s) == std::vector<std::uint64_t>{2, 3});
}

TEST_CASE("a LAMMPS data file is read with its box, density and type map", "[lammps]") {
  // xlo/ylo nonzero, an atom outside by a bit, density 2, no Velocities, extra sections
  const std::string text =
      "LAMMPS data file via write_data, version 29 Sep 2021, timestep = 500\n\n"
      "3 atoms\n5 atom types\n0 bonds\n\n-5 5 xlo xhi\n2 12 ylo yhi\n-1 9 zlo zhi\n\n"
      "Masses\n\n1 1\n2 1\n3 1\n4 1\n5 1\n\n"
      "Atoms # sphere\n\n"
      "7 5 1 2 -4.5 3 1 0 0 0\n"
      "3 1 1.0 1 5.25 11.5 2 1 -1 0\n"
      "5 2 2.0 1 0 7 4   # trailing comment\n";
  storage::TypeMap types;
  types.fine_types = {1, 5};
  types.coarse_types = {2};
  types.frozen_types = {5};
  const core::State s = storage::parse_lammps_data(text, "x.data", types);
  REQUIRE(s.particles.size() == 3);
  CHECK(s.particles.id == std::vector<std::uint64_t>{2, 4, 6});  // sorted, LAMMPS id - 1
  CHECK(s.box.lx == 10.0);
  CHECK(s.box.ly == 10.0);
  // id 3: x = 5.25 - (-5) = 10.25 -> 0.25 and one more crossing; y = 11.5 - 2 = 9.5
  CHECK(s.particles.position[0] == Vec3(0.25, 9.5, 2));
  CHECK(s.particles.image_x[0] == 2);
  CHECK(s.particles.image_y[0] == -1);
  CHECK(s.particles.species[0] == core::Species::fine);
  CHECK(s.particles.species[1] == core::Species::coarse);
  CHECK(s.particles.position[1] == Vec3(5, 5, 4));
  // id 7: frozen fine of type 5, density 2
  CHECK(s.particles.frozen[2] == 1);
  CHECK(s.particles.position[2] == Vec3(0.5, 1, 1));
  CHECK(s.particles.radius[2] == 0.5);
  CHECK(s.particles.mass[2] == Approx(2.0 * std::acos(-1.0) / 6.0).epsilon(1e-15));
  CHECK(s.particles.velocity[2] == Vec3::Zero());
  CHECK(s.step == 0);
}

TEST_CASE("data file errors name the file, the line and the problem", "[lammps]") {
  CHECK_THAT(error_of(small_file("1 1 1.0 1.0 1.0 1.0\n")),
             Contains("pile.data:12:") && Contains("7 or 10 columns"));
  CHECK_THAT(
      error_of("t\n\n2 atoms\n\n0 10 xlo xhi\n0 10 ylo yhi\n\nAtoms # atomic\n\n1 1 1 1 1\n"),
      Contains("pile.data:8:") && Contains("atom_style atomic"));
  CHECK_THAT(error_of("t\n\n2 atoms\n0 10 xlo xhi\n0 10 ylo yhi\n\nVelocities\n\n1 0 0 0 0 0 0\n"),
             Contains("pile.data: no Atoms section"));
  CHECK_THAT(error_of("t\n\n0 10 xlo xhi\n0 10 ylo yhi\n"), Contains("no \"N atoms\""));
  CHECK_THAT(error_of("t\n\n1 atoms\n0 10 xlo xhi\n"), Contains("ylo yhi"));
  CHECK_THAT(error_of(small_file("1 1 1.0 1.0 1.0 1.0 1.0\n2 7 2.0 1.0 4.0 4.0 2.0\n")),
             Contains("pile.data:13:") && Contains("type 7") && Contains("outside 1..4"));
  storage::TypeMap only_fine;
  only_fine.fine_types = {1};
  only_fine.coarse_types = {};
  only_fine.frozen_types = {};
  CHECK_THAT(error_of(small_file(), only_fine), Contains("pile.data:13:") &&
                                                    Contains("atom 2 has type 2") &&
                                                    Contains("does not name"));
  CHECK_THAT(error_of(small_file("1 1 1.0 1.0 1.0 1.0 1.0\n1 2 2.0 1.0 4.0 4.0 2.0\n")),
             Contains("pile.data:13:") && Contains("duplicate atom id 1 (first on line 12)"));
  CHECK_THAT(error_of(small_file("1 1 1.0 1.0 nan 1.0 1.0\n2 2 2.0 1.0 4.0 4.0 2.0\n")),
             Contains("pile.data:12:") && Contains("x: \"nan\" is not a finite number"));
  CHECK_THAT(error_of(small_file("1 1 1.0 1.0 1.0 1.0 1.0\n2 2 inf 1.0 4.0 4.0 2.0\n")),
             Contains("pile.data:13:") && Contains("diameter: \"inf\""));
  CHECK_THAT(error_of(small_file("1 1 1.0 1.0 1.0 1.0 1.0\n2 2 2.0 1.0 4.0 4.0 2.0x\n")),
             Contains("pile.data:13:") && Contains("\"2.0x\" is not a number"));
  CHECK_THAT(error_of(small_file("1 1 1.0 1.0 1.0 1.0 1.0\n")),
             Contains("has 1 atoms, the header says 2"));
  CHECK_THAT(error_of(small_file("1 1 1.0 1.0 1.0 1.0 1.0\n2 2 0 1.0 4.0 4.0 2.0\n")),
             Contains("diameter must be > 0"));
  CHECK_THAT(error_of(small_file("1 1 1.0 1.0 1.0 1.0 1.0 0 0 1\n2 2 2.0 1.0 4.0 4.0 2.0\n")),
             Contains("iz = 1"));
  CHECK_THAT(error_of(small_file("1 1 1.0 1.0 25.0 1.0 1.0\n2 2 2.0 1.0 4.0 4.0 2.0\n")),
             Contains("outside the periodic box"));
  CHECK_THAT(error_of(small_file(),
                      [] {
                        storage::TypeMap t;
                        t.coarse_types = {2, 3};
                        return t;
                      }()),
             Contains("type map: type 3 is both fine and coarse"));

  const std::string vel = "\nVelocities\n\n1 0 0 0 0 0 0\n";
  CHECK_THAT(error_of(small_file(small_file().substr(small_file().find("1 1 1.0")), vel)),
             Contains("Velocities section has 1 atoms"));
  CHECK_THAT(error_of(small_file(small_file().substr(small_file().find("1 1 1.0")),
                                 vel + "2 0 0 0 0 0\n")),
             Contains("pile.data:18:") && Contains("7 columns"));
  CHECK_THAT(error_of(small_file(small_file().substr(small_file().find("1 1 1.0")),
                                 vel + "9 0 0 0 0 0 0\n")),
             Contains("pile.data:18:") && Contains("atom 9, which has no Atoms line"));
  CHECK_THAT(error_of(small_file(small_file().substr(small_file().find("1 1 1.0")),
                                 vel + "1 0 0 0 0 0 0\n")),
             Contains("pile.data:18:") && Contains("duplicate velocity for atom 1"));
  // Chute's neighbour search needs each side to span two interaction ranges
  CHECK_THAT(error_of("t\n\n1 atoms\n0 2.9 xlo xhi\n0 10 ylo yhi\n\nAtoms\n\n1 1 1 1 1 1 1\n"),
             Contains("smaller than twice the largest interaction range"));
}

TEST_CASE("a run start hashes the exact bytes it parses", "[lammps]") {
  test::ScratchDir dir;
  const auto file = dir.path() / "pile.data";
  { std::ofstream(file) << small_file(); }
  const auto start = storage::load_lammps_start(file, {});
  CHECK(start.sha256 == core::sha256_hex(small_file()));
  CHECK(start.state.particles.size() == 2);
  CHECK(storage::load_lammps_start(file, {}, start.sha256).sha256 == start.sha256);
  { std::ofstream(file) << small_file("1 1 1.0 1.0 1.0 1.0 1.5\n2 2 2.0 1.0 4.0 4.0 2.0\n"); }
  try {
    storage::load_lammps_start(file, {}, start.sha256);
    FAIL("a changed file was accepted");
  } catch (const storage::LammpsDataError& e) {
    CHECK_THAT(std::string(e.what()), Contains("pile.data") && Contains("the file has changed"));
  }
  CHECK(storage::resolve_lammps_data_path("/x/y/m.toml", "p.data") == "/x/y/p.data");
  CHECK(storage::resolve_lammps_data_path("/x/y/m.toml", "/abs/p.data") == "/abs/p.data");
}

TEST_CASE("type lists and maps", "[lammps]") {
  CHECK(storage::parse_type_list("1,3") == std::vector<int>{1, 3});
  CHECK(storage::parse_type_list(" 2 , 4 ,7") == std::vector<int>{2, 4, 7});
  CHECK(storage::parse_type_list("").empty());
  CHECK_THROWS_WITH(storage::parse_type_list("1,,3"), Contains("comma-separated"));
  CHECK_THROWS_WITH(storage::parse_type_list("0"), Contains("comma-separated"));
  CHECK_THROWS_WITH(storage::parse_type_list("1,1"), Contains("listed twice"));
  const storage::TypeMap t = storage::type_map("1,5", "2", "5");
  CHECK(t.fine_types == std::vector<int>{1, 5});
  CHECK_THROWS_WITH(storage::type_map("1", "2", "3"), Contains("neither fine nor coarse"));
  CHECK(storage::TypeMap{}.validate().empty());
}

TEST_CASE("the [initial] keys are read, validated and part of the run id", "[lammps][manifest]") {
  using provenance::parse_manifest;
  const auto m = parse_manifest(
      "[initial]\nlammps_data = \"pile.data\"\nfine_types = \"1, 5\"\ncoarse_types = \"2\"\n"
      "frozen_types = \"5\"\n",
      "m.toml");
  CHECK(m.initial.lammps_data == "pile.data");
  CHECK(m.initial.fine_types == "1, 5");
  CHECK(m.initial.lammps_data_sha256.empty());
  const provenance::Manifest defaults;
  CHECK(defaults.initial.lammps_data.empty());
  CHECK(storage::type_map(defaults.initial.fine_types, defaults.initial.coarse_types,
                          defaults.initial.frozen_types)
            .fine_types == std::vector<int>{1, 3});

  auto error_of = [](const std::string& toml) -> std::string {
    try {
      parse_manifest(toml, "m.toml");
    } catch (const provenance::ManifestError& e) {
      return e.what();
    }
    FAIL("accepted " << toml);
    return {};
  };
  CHECK_THAT(error_of("[initial]\nfine_types = \"1;3\"\n"),
             Contains("m.toml:2:") && Contains("initial.fine_types"));
  CHECK_THAT(error_of("[initial]\nfine_types = [1, 3]\n"), Contains("initial.fine_types"));
  CHECK_THAT(error_of("[initial]\nlammps_data_sha256 = \"abc\"\n"),
             Contains("initial.lammps_data_sha256"));
  CHECK_THAT(error_of("[initial]\ncoarse_types = \"2,3\"\n"), Contains("both list type 3"));
  CHECK_THAT(error_of("[initial]\nfrozen_types = \"3,9\"\n"),
             Contains("frozen_types lists type 9"));

  // The file's digest is part of the canonical text: another file, another run.
  const auto code = provenance::build_info();
  provenance::Manifest a = m, b = m;
  a.initial.lammps_data_sha256 = core::sha256_hex("one file");
  b.initial.lammps_data_sha256 = core::sha256_hex("another file");
  CHECK_THAT(provenance::canonical_text(a, code),
             Contains("\ninitial.lammps_data_sha256 = \"" + a.initial.lammps_data_sha256 + "\"\n"));
  CHECK(provenance::manifest_run_id(a, code) != provenance::manifest_run_id(b, code));
  CHECK(provenance::parse_canonical(provenance::canonical_text(a, code), "rec")
            .manifest.initial.lammps_data_sha256 == a.initial.lammps_data_sha256);
}

TEST_CASE("in.chute spells out the model with exact numbers", "[lammps]") {
  experiments::LammpsModel m;
  m.contact.k_n = 3.8e5 * std::acos(-1.0) / 6.0;
  m.contact.tangential_damping = 0.25;
  m.dt = 5e-5;
  m.angle_deg = 22.5;
  m.wall_z = 0.0;
  storage::LammpsInputOptions o;
  o.steps = 1234;
  o.dump_every = 10;
  const std::string s = storage::lammps_input_text(m, o);
  char kn[32], kt[32], x[32];
  std::snprintf(kn, sizeof kn, "%.17g", m.contact.k_n);
  std::snprintf(kt, sizeof kt, "%.17g", m.contact.k_t());
  std::snprintf(x, sizeof x, "%.17g", experiments::tsuji_input(m.contact.damping_factor()));
  const std::string law = std::string("hooke ") + kn + " " + x + " tangential linear_history " +
                          kt + " 0.25 0.5 damping tsuji";
  CHECK_THAT(s, Contains("\npair_coeff * * " + law + "\n"));
  CHECK_THAT(s, Contains("\nfix floor mobile wall/gran granular " + law + " zplane 0 NULL\n"));
  CHECK_THAT(s, Contains("\nunits lj\natom_style sphere\n"));
  CHECK_THAT(s, Contains("\nboundary p p fm\n"));
  CHECK_THAT(s, Contains("\ncomm_modify vel yes\n"));
  CHECK_THAT(s, Contains("\nfix gravity mobile gravity 1.0 chute 22.5\n"));
  CHECK_THAT(s, Contains("\nfix base base freeze\n"));
  CHECK_THAT(s, Contains("exclude group base base"));
  CHECK_THAT(s, Contains("\nfix integrate mobile nve/sphere\n"));
  CHECK_THAT(s, Contains("\ntimestep 5.0000000000000002e-05\n"));
  CHECK_THAT(s, Contains("\nvariable steps index 1234\n"));
  CHECK_THAT(s, Contains("\nvariable dump_every index 10\n"));
  CHECK_THAT(s, Contains("Contact history (tangential springs) does not travel in a data file"));
  // the floor comes before gravity: forces are summed in Chute's order
  CHECK(s.find("fix floor") < s.find("fix gravity"));
  // e = 1: no dissipation, velocity damping with coefficient 0
  m.contact.restitution = 1.0;
  CHECK_THAT(
      storage::lammps_input_text(m, o),
      Contains(std::string("hooke ") + kn + " 0.0 tangential") && Contains("damping velocity"));
  m.wall_z.reset();
  CHECK_THAT(storage::lammps_input_text(m, o), !Contains("fix floor"));
}

TEST_CASE("chute export-lammps writes a data file and an input", "[lammps]") {
  test::ScratchDir dir;
  const auto manifest = dir.path() / "m.toml";
  {
    std::ofstream(manifest)
        << "preset = \"tiny\"\n[run]\nsettle_max_time = 0.05\nangle_deg = 24.0\n";
  }
  const std::string cmd = std::string(CHUTE_BINARY) + " export-lammps '" + manifest.string() +
                          "' --steps 100 -o '" + (dir.path() / "out").string() +
                          "' > /dev/null 2>&1";
  REQUIRE(std::system(cmd.c_str()) == 0);
  const core::State s = storage::read_lammps_data(dir.path() / "out" / "state.data", {});
  CHECK(s.particles.size() > 0);
  CHECK(!storage::frozen_ids(s).empty());
  const std::string in = test::read_file(dir.path() / "out" / "in.chute");
  CHECK_THAT(in, Contains("fix gravity mobile gravity 1.0 chute 24\n"));

  // and a manifest can start from that file: the export of 0 steps from it is the file
  // itself (settling skipped, same particles)
  { std::ofstream(manifest) << "preset = \"tiny\"\n[initial]\nlammps_data = \"out/state.data\"\n"; }
  const std::string again = std::string(CHUTE_BINARY) + " export-lammps '" + manifest.string() +
                            "' -o '" + (dir.path() / "again").string() + "' > /dev/null 2>&1";
  REQUIRE(std::system(again.c_str()) == 0);
  const core::State t = storage::read_lammps_data(dir.path() / "again" / "state.data", {});
  require_same_particles(s.particles, t.particles);
}

TEST_CASE("chute export-lammps RUN@STEP writes that checkpoint's particles", "[lammps]") {
  test::ScratchDir dir;
  const auto store = (dir.path() / "store").string();
  const auto manifest =
      (std::filesystem::path(CHUTE_SOURCE_DIR) / "tests" / "manifests" / "wf_flow.toml").string();
  const std::string run = std::string(CHUTE_BINARY) + " run '" + manifest + "' --store '" + store +
                          "' > '" + (dir.path() / "run.out").string() + "' 2>&1";
  REQUIRE(std::system(run.c_str()) == 0);
  const storage::RunStore rs(store);
  const auto ids = rs.list_runs();
  REQUIRE(ids.size() == 1);
  const storage::CheckpointRef checkpoint = rs.status(ids[0]).checkpoints.at(2);
  const std::string target = ids[0].substr(0, 10) + "@" + std::to_string(checkpoint.step);
  const std::string cmd = std::string(CHUTE_BINARY) + " export-lammps " + target + " --store '" +
                          store + "' -o '" + (dir.path() / "out").string() + "' > /dev/null 2>&1";
  REQUIRE(std::system(cmd.c_str()) == 0);
  const core::State data = storage::read_lammps_data(dir.path() / "out" / "state.data", {});
  const core::State saved = storage::read_checkpoint(rs.objects(), checkpoint.address).state;
  require_same_particles(saved.particles, data.particles);
  // The input carries the run's recorded model.
  CHECK_THAT(test::read_file(dir.path() / "out" / "in.chute"),
             Contains("fix gravity mobile gravity 1.0 chute 22\n"));

  // A step without a checkpoint is refused with the steps that have one.
  const std::string bad = std::string(CHUTE_BINARY) + " export-lammps " + ids[0] + "@1 --store '" +
                          store + "' -o '" + (dir.path() / "bad").string() + "' 2> '" +
                          (dir.path() / "bad.err").string() + "'";
  CHECK(std::system(bad.c_str()) != 0);
  CHECK_THAT(test::read_file(dir.path() / "bad.err"),
             Contains("no checkpoint at step 1") && Contains(std::to_string(checkpoint.step)));
  CHECK_FALSE(std::filesystem::exists(dir.path() / "bad"));
}

TEST_CASE("a state with NaN or infinity is never written as a data file",
          "[storage][lammps_data][hardening]") {
  // varied_state's first particle carries an infinity and a NaN on purpose (codec tests):
  // made finite here, it is written; spoiled again, it is not.
  auto finite_state = [] {
    core::State s = test::varied_state(20, 3);
    s.particles.velocity[0] = core::Vec3(0.0, 0.0, 0.0);
    s.particles.angular_velocity[0] = core::Vec3(0.0, 0.0, 0.0);
    return s;
  };
  core::State s = finite_state();
  REQUIRE_NOTHROW(storage::lammps_data_text(s, "fine"));
  s.particles.position[7].x() = std::nan("");
  CHECK_THROWS_WITH(
      storage::lammps_data_text(s, "nan"),
      Contains("particle " + std::to_string(s.particles.id[7])) && Contains("non-finite"));
  s = finite_state();
  s.particles.velocity[3].z() = INFINITY;
  CHECK_THROWS_WITH(storage::lammps_data_text(s, "inf"), Contains("non-finite"));
}
