// A LAMMPS data-file start is checked before any run exists (provenance/run/start_check.hpp):
// each of these used to end as a "finished" run with NaN or a nonsense pile.
#include <catch2/catch.hpp>

#include <fstream>
#include <functional>

#include "experiments/chute_pile.hpp"
#include "experiments/chute_setup.hpp"
#include "provenance/run/lammps_start.hpp"
#include "provenance/manifest/manifest_adapters.hpp"
#include "storage/lammps_data.hpp"
#include "support/storage_fixtures.hpp"

using namespace chute;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {

// The tiny pile, spoiled by `spoil`, written as start.data with a manifest naming it; the
// error pinning it gives ("(accepted)" if none).
std::string error_for(const std::function<void(core::State&)>& spoil,
                      const std::string& extra = "") {
  test::ScratchDir dir;
  provenance::Manifest m = provenance::parse_manifest("preset = \"tiny\"\n", "tiny");
  core::State s = experiments::build_pile(provenance::pile_spec(m)).state;
  spoil(s);
  storage::write_lammps_data(dir.path() / "start.data", s, "spoiled start");
  const fs::path file = dir.path() / "m.toml";
  std::ofstream(file) << "preset = \"tiny\"\n[geometry]\nresting_height = 16.0\n"
                      << "[initial]\nlammps_data = \"start.data\"\n"
                      << extra;
  try {
    provenance::pin_lammps_start(provenance::load_manifest(file), file);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(accepted)";
}

// Index of the first mobile particle (the base comes first).
std::size_t mobile(const core::State& s, std::size_t nth = 0) {
  for (std::size_t k = 0; k < s.particles.size(); ++k)
    if (!s.particles.frozen[k] && nth-- == 0) return k;
  FAIL("no mobile particle");
  return 0;
}

}  // namespace

TEST_CASE("an intact pile is accepted", "[provenance][start_check][hardening]") {
  CHECK(error_for([](core::State&) {}) == "(accepted)");
}

TEST_CASE("two atoms at one place are refused", "[provenance][start_check][hardening]") {
  const auto e = error_for([](core::State& s) {
    s.particles.position[mobile(s, 1)] = s.particles.position[mobile(s, 0)];
  });
  CHECK_THAT(e, Contains("initial.lammps_data") && Contains("overlap by") && Contains("atom"));
}

TEST_CASE("a nearly empty box is refused before the engine sizes its grids for it",
          "[provenance][start_check][hardening]") {
  // The tiny pile in a box 200 times wider each way: thousands of d^2 of base per atom.
  const auto e = error_for([](core::State& s) {
    s.box.lx *= 200.0;
    s.box.ly *= 200.0;
  });
  CHECK_THAT(e, Contains("initial.lammps_data") && Contains("per atom, more than 100"));
}

TEST_CASE("absurd velocities, densities and diameters are refused",
          "[provenance][start_check][hardening]") {
  CHECK_THAT(error_for([](core::State& s) { s.particles.velocity[mobile(s)].x() = 1e300; }),
             Contains("radii per step"));
  CHECK_THAT(error_for([](core::State& s) { s.particles.mass[mobile(s)] *= 1e300; }),
             Contains("density"));
  CHECK_THAT(error_for([](core::State& s) { s.particles.mass[mobile(s)] *= 1e-300; }),
             Contains("density"));
  CHECK_THAT(error_for([](core::State& s) {
               const std::size_t k = mobile(s);
               s.particles.radius[k] = 0.025;
               s.particles.mass[k] = core::sphere_mass(0.025);
             }),
             Contains("diameter 0.05"));
}

TEST_CASE("atoms below the floor and piles with nothing mobile are refused",
          "[provenance][start_check][hardening]") {
  CHECK_THAT(error_for([](core::State& s) { s.particles.position[mobile(s)].z() = -3.0; }),
             Contains("below the floor"));
  CHECK_THAT(error_for([](core::State& s) {
               for (auto& f : s.particles.frozen) f = 1;
             }),
             Contains("no atom is mobile"));
}

TEST_CASE("the time step is checked against the file's own particles",
          "[provenance][start_check][hardening]") {
  // Light but allowed particles (density 1e-3) make the fastest collision 30 times shorter.
  CHECK_THAT(error_for([](core::State& s) {
               for (std::size_t k = 0; k < s.particles.size(); ++k) s.particles.mass[k] *= 1.1e-3;
             }),
             Contains("run.dt") && Contains("lightest particles"));
}
