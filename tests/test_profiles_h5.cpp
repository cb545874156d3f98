// The HDF5 profile file: round trip, byte-identical rewrites, resume after a kill,
// reading a killed run's file, and an independent read with Python's h5py.
#include <catch2/catch.hpp>
#include "support/missing_tool.hpp"

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>

#include "experiments/bagnold.hpp"
#include "experiments/observables_energy.hpp"
#include "experiments/observables_segregation.hpp"
#include "experiments/observables_summary.hpp"
#include "experiments/profiles.hpp"
#include "experiments/rdf.hpp"
#include "storage/profiles_h5.hpp"

#include <hdf5.h>
#include <sys/wait.h>
#include <unistd.h>

using namespace chute;
using namespace chute::experiments;
namespace fs = std::filesystem;

namespace {

double hash_noise(std::uint64_t k) {  // splitmix64 -> [-1, 1)
  std::uint64_t z = k + 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  z ^= z >> 31;
  return static_cast<double>(z >> 11) * 0x1.0p-52 - 1.0;
}

// A synthetic "run": a layered pile (three fine layers, one coarse layer of alpha = 3,
// repeated, with a coarse block on top), its particles jittered per sample, moving with a
// Bagnold profile plus noise; the coarse layers sink a little over time so the
// segregation index evolves. Kinetic energy with two injected bursts.
constexpr double kDt = 1e-3;
constexpr double kAlpha = 3.0;
constexpr double kAngle = 22.0;
const core::Box kBox{24.0, 24.0};

ProfileGrid run_grid() {
  ProfileGrid g;
  g.z_min = 0.0;
  g.z_max = 40.0;
  g.bin_width = 0.01;
  g.variance_bin_width = 0.5;
  return g;
}

core::Particles configuration(int sample) {
  core::Particles p;
  std::uint64_t id = 1;
  auto jitter = [&](std::uint64_t salt) { return 0.04 * hash_noise(salt * 1000003 + sample); };
  auto place = [&](core::Species s, double r, double a, double z) {
    const int m = static_cast<int>(std::lround(kBox.lx / a));
    for (int j = 0; j < m; ++j) {
      for (int i = 0; i < m; ++i) {
        const core::Vec3 x((i + 0.5) * a, (j + 0.5) * a, z + jitter(id));
        p.add(id, s, false, r, core::sphere_mass(r), x);
        ++id;
      }
    }
  };
  // A frozen base, excluded from everything.
  for (int i = 0; i < 24; ++i) {
    p.add(id++, core::Species::fine, true, 0.5, core::sphere_mass(0.5), {i + 0.5, 0.5, 0.0});
  }
  const double sink = 0.002 * sample;  // coarse layers drift down with time
  double z = 0.5;
  for (int block = 0; block < 4; ++block) {
    for (int l = 0; l < 3; ++l, z += 1.0) place(core::Species::fine, 0.5, 1.0, z);
    place(core::Species::coarse, 0.5 * kAlpha, kAlpha, z + 1.0 - sink * block);
    z += kAlpha;
  }
  for (int l = 0; l < 2; ++l, z += kAlpha) {
    place(core::Species::coarse, 0.5 * kAlpha, kAlpha, z + 1.0 - sink);
  }
  // Bagnold velocities with noise, H ~ z of the top.
  BagnoldOptions o;
  const double h = z;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.frozen[i] != 0) continue;
    const double zi = p.position[i].z();
    const std::uint64_t k = p.id[i] * 7919 + static_cast<std::uint64_t>(sample);
    p.velocity[i] = {0.1 * bagnold_scale(h, o) * bagnold_shape(zi, h) + 0.3 * hash_noise(3 * k),
                     0.2 * hash_noise(3 * k + 1), 0.2 * hash_noise(3 * k + 2)};
    p.angular_velocity[i] = {0.0, 0.5 * hash_noise(5 * k), 0.0};
  }
  return p;
}

std::uint64_t profile_step(int i) {
  return static_cast<std::uint64_t>(i) * 50000;
}
std::uint64_t energy_step(int j) {
  return static_cast<std::uint64_t>(j) * 500;
}
constexpr int kProfiles = 13;  // t = 0, 50, ..., 600
constexpr int kEnergies = 1201;

TimedProfile profile_sample(int i, SegregationNormalizer& norm) {
  const core::Particles p = configuration(i);
  TimedProfile s;
  s.step = profile_step(i);
  s.time = static_cast<double>(s.step) * kDt;
  s.profile = compute_profile(p, kBox, run_grid());
  s.segregation = norm.apply(segregation(p, flow_height(s.profile)));
  return s;
}

KineticEnergySample energy_sample(int j) {
  KineticEnergySample e;
  e.step = energy_step(j);
  e.time = static_cast<double>(e.step) * kDt;
  e.translational = 5000.0 * (1.0 + 0.1 * hash_noise(j));
  for (double c : {180.0, 420.0}) {
    const double u = (e.time - c) / 4.0;
    e.translational += 40000.0 * std::exp(-0.5 * u * u);
  }
  e.rotational = 0.05 * e.translational;
  return e;
}

storage::ProfilesMeta run_meta() {
  storage::ProfilesMeta m;
  m.run_id = "5f1c0ffee0ddba11-synthetic-test-run";
  m.alpha = kAlpha;
  m.coarse_mass_fraction = 0.5;
  m.angle_deg = kAngle;
  m.box_lx = kBox.lx;
  m.box_ly = kBox.ly;
  m.dt = kDt;
  m.profile_every = 50.0;
  m.kinetic_energy_every = 0.5;
  m.average_window = 200.0;
  m.flow_start_step = 0;  // the synthetic run "tilts" at step 0: time = step * dt
  m.grid = run_grid();
  return m;
}

// The samples a run takes in [from, to] of profile/energy index, in the run loop's order:
// at each step the energy first, then the profile.
void run_samples(storage::ProfilesWriter& w, SegregationNormalizer& norm, std::uint64_t from_step,
                 std::uint64_t to_step) {
  for (int j = 0; j < kEnergies; ++j) {
    const std::uint64_t step = energy_step(j);
    if (step < from_step || step > to_step) continue;
    w.append_kinetic_energy(energy_sample(j));
    if (step % 50000 == 0) w.append_profile(profile_sample(static_cast<int>(step / 50000), norm));
  }
}

// The end of a run as the run loop does it: the summary from the stored samples (only the
// averaged window's profiles read), written, then the canonical rewrite.
void finish(storage::ProfilesWriter& w, const fs::path& path) {
  const storage::ProfilesMeta& m = w.meta();
  SummaryOptions o;
  o.average_window = m.average_window;
  o.dt = m.dt;
  o.alpha = m.alpha;
  o.bagnold.angle_deg = m.angle_deg;
  o.bagnold.phi0 = m.phi0;
  o.bursts.baseline_window = 100.0;
  storage::ReadOptions read;
  read.profiles_from_step = summary_first_step(profile_step(kProfiles - 1), o);
  const storage::ProfilesData d = storage::read_profiles(path, read);
  CHECK(d.profiles.front().profile.phi.empty());  // outside the window: not read
  CHECK_FALSE(d.profiles.back().profile.phi.empty());
  RdfOptions ro;
  ro.alpha = d.meta.alpha;
  ro.bin_width = 0.1;
  w.write_summary(summarize(d.profiles, d.kinetic_energy, o,
                            radial_distribution(configuration(kProfiles - 1), kBox, ro)));
  w.finalize();
}

// One directory per test process (ctest runs test cases, and other checkouts, in
// parallel), removed at exit unless CHUTE_KEEP_TEST_FILES is set (to plot the files).
class ScratchDir {
 public:
  ScratchDir()
      : dir_(fs::temp_directory_path() / ("chute_test_profiles_h5." + std::to_string(getpid()))) {
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  ~ScratchDir() {
    std::error_code ignored;
    if (std::getenv("CHUTE_KEEP_TEST_FILES") == nullptr) fs::remove_all(dir_, ignored);
  }
  const fs::path& dir() const { return dir_; }

 private:
  fs::path dir_;
};

fs::path scratch(const std::string& name) {
  static const ScratchDir scratch_dir;
  return scratch_dir.dir() / name;
}

std::string bytes_of(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

bool same(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](double x, double y) {
           return (std::isnan(x) && std::isnan(y)) || x == y;
         });
}

bool same(const Profile& a, const Profile& b) {
  bool ok = a.grid == b.grid && a.variance_grid == b.variance_grid &&
            a.clipped_volume == b.clipped_volume;
  for (auto m :
       {&Profile::phi, &Profile::phi_fine, &Profile::phi_coarse, &Profile::phi_c, &Profile::vx,
        &Profile::vy, &Profile::vz, &Profile::shear_rate, &Profile::weight_fine,
        &Profile::weight_coarse, &Profile::var_fine, &Profile::var_coarse}) {
    ok = ok && same(a.*m, b.*m);
  }
  for (int c = 0; c < 3; ++c) {
    ok = ok && same(a.var_fine_xyz[c], b.var_fine_xyz[c]) &&
         same(a.var_coarse_xyz[c], b.var_coarse_xyz[c]);
  }
  return ok;
}

bool same_double(double a, double b) {
  return (std::isnan(a) && std::isnan(b)) || a == b;
}

}  // namespace

TEST_CASE("profiles round-trip through HDF5", "[observables][profiles_h5]") {
  const fs::path path = scratch("roundtrip.h5");
  SegregationNormalizer norm;
  std::vector<TimedProfile> written;
  {
    auto w = storage::ProfilesWriter::create(path, run_meta());
    for (int i = 0; i < 3; ++i) {
      written.push_back(profile_sample(i, norm));
      w.append_profile(written.back());
      w.append_kinetic_energy(energy_sample(i));
    }
    CHECK(w.profile_count() == 3);
    CHECK(w.kinetic_energy_count() == 3);
    CHECK(*w.segregation_reference() == written[0].segregation.index);
    // The profile must be on the file's grid.
    TimedProfile wrong = written[0];
    wrong.profile.grid.width = 0.02;
    CHECK_THROWS_AS(w.append_profile(wrong), storage::ProfilesError);
    w.close();
  }
  const storage::ProfilesData d = storage::read_profiles(path);
  const storage::ProfilesMeta m = run_meta();
  CHECK(d.meta.run_id == m.run_id);
  CHECK(d.meta.alpha == m.alpha);
  CHECK(d.meta.dt == m.dt);
  CHECK(d.meta.flow_start_step == m.flow_start_step);
  CHECK(d.meta.grid.bin_width == m.grid.bin_width);
  CHECK(d.meta.grid.z_max == m.grid.z_max);
  REQUIRE(d.profiles.size() == 3);
  for (int i = 0; i < 3; ++i) {
    CHECK(d.profiles[i].step == written[i].step);
    CHECK(d.profiles[i].time == written[i].time);
    CHECK(same(d.profiles[i].profile, written[i].profile));
    CHECK(d.profiles[i].segregation.index == written[i].segregation.index);
    CHECK(d.profiles[i].segregation.index_normalized == written[i].segregation.index_normalized);
    CHECK(d.profiles[i].segregation.flow_height == written[i].segregation.flow_height);
    CHECK(d.kinetic_energy[i].translational == energy_sample(i).translational);
    CHECK(d.kinetic_energy[i].rotational == energy_sample(i).rotational);
  }
  CHECK_FALSE(d.summary.has_value());
  // A file written by something else is refused.
  CHECK_THROWS_AS(storage::read_profiles(scratch("missing.h5")), storage::ProfilesError);
}

TEST_CASE("the summary round-trips and holds the paper's end products",
          "[observables][profiles_h5]") {
  const fs::path path = scratch("run.h5");
  SegregationNormalizer norm;
  {
    auto w = storage::ProfilesWriter::create(path, run_meta());
    run_samples(w, norm, 0, profile_step(kProfiles - 1));
    finish(w, path);
  }
  const storage::ProfilesData d = storage::read_profiles(path);
  REQUIRE(d.summary.has_value());
  const RunSummary& s = *d.summary;
  CHECK(s.samples == 4);  // t = 450, 500, 550, 600: the final 200 time units
  CHECK(s.window_end_time == 600.0);
  CHECK(s.window_start_time == 400.0);
  CHECK(s.rolling_width == 2.0 * (1.0 + kAlpha));
  CHECK(s.phi_c_window.size() == s.average.grid.count);
  // Top coarse layer centred at 28.5 (r = 1.5): phi drops below 0.35 at 28.5 + 1.12.
  CHECK(s.flow_height > 29.0);
  CHECK(s.flow_height < 30.0);
  // Velocities follow 0.1 x Bagnold for H = 30.5, the fit uses the measured H.
  CHECK(s.bagnold.amplitude == Approx(0.1).epsilon(0.1));
  CHECK(s.bagnold.r_squared > 0.9);
  REQUIRE(s.bursts.size() == 2);
  CHECK(s.bursts[0].peak_time == Approx(180.0).margin(2.0));
  CHECK(s.bursts[1].peak_time == Approx(420.0).margin(2.0));
  REQUIRE(s.rdf.has_value());
  CHECK(s.rdf->particles == 6 * 64);
  // The summary read back equals one recomputed from the stored samples.
  SummaryOptions o;
  o.average_window = d.meta.average_window;
  o.dt = d.meta.dt;
  o.alpha = d.meta.alpha;
  o.bursts.baseline_window = 100.0;
  const RunSummary again = summarize(d.profiles, d.kinetic_energy, o);
  CHECK(same(again.average, s.average));
  CHECK(same(again.phi_c_window, s.phi_c_window));
  CHECK(again.bagnold.amplitude == s.bagnold.amplitude);
  CHECK(same(again.bagnold.fitted, s.bagnold.fitted));
  CHECK(again.bursts.size() == s.bursts.size());
  CHECK(same_double(again.bursts[1].flow_height_end, s.bursts[1].flow_height_end));
  // The normalized index starts at exactly one.
  CHECK(d.profiles[0].segregation.index_normalized == 1.0);
  CHECK(d.profiles.back().segregation.index_normalized < 1.0);
  CHECK_THROWS_AS(storage::ProfilesWriter::open(path), storage::ProfilesError);
}

TEST_CASE("the same samples give byte-identical files", "[observables][profiles_h5]") {
  const fs::path a = scratch("same_a.h5"), b = scratch("same_b.h5");
  for (const fs::path& p : {a, b}) {
    SegregationNormalizer norm;
    auto w = storage::ProfilesWriter::create(p, run_meta());
    run_samples(w, norm, 0, profile_step(4));
    w.close();
    // More than a second apart, so any stored timestamp would differ.
    if (p == a) std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  }
  CHECK(bytes_of(a) == bytes_of(b));
  CHECK(bytes_of(a).size() > 10000);
  // The canonical rewrite is reproducible too, and a fixed point: rewriting a canonical
  // file from its content (in memory or streamed by truncation) gives the same bytes.
  storage::write_profiles(a, storage::read_profiles(a));
  storage::write_profiles(b, storage::read_profiles(b));
  CHECK(bytes_of(a) == bytes_of(b));
  const std::string canonical = bytes_of(a);
  storage::truncate_profiles(a, profile_step(4));
  CHECK(bytes_of(a) == canonical);
}

TEST_CASE("canonical rewrites stream many samples in blocks", "[observables][profiles_h5]") {
  // A small grid and 150 samples: more than one block of rows in every column.
  storage::ProfilesMeta m = run_meta();
  m.grid.z_max = 3.0;
  m.grid.bin_width = 0.1;
  m.grid.variance_bin_width = 1.0;
  m.flow_start_step = 7;
  auto sample = [&](int i) {
    core::Particles p;
    p.add(1, core::Species::fine, false, 0.5, core::sphere_mass(0.5), {1.0, 1.0, 1.0 + 0.01 * i});
    p.add(2, core::Species::coarse, false, 0.7, core::sphere_mass(0.7), {3.0, 3.0, 1.5});
    p.velocity[0] = {0.1 * i, 0.0, 0.0};
    TimedProfile s;
    s.step = static_cast<std::uint64_t>(i) * 10;
    s.time = s.step * m.dt;
    s.profile = compute_profile(p, kBox, m.grid);
    s.segregation = segregation(p, 2.0);
    return s;
  };
  auto write = [&](const fs::path& path, int samples) {
    auto w = storage::ProfilesWriter::create(path, m);
    for (int i = 0; i < samples; ++i) {
      KineticEnergySample e = energy_sample(i);
      e.step = static_cast<std::uint64_t>(i) * 10;  // on the profiles' steps
      w.append_kinetic_energy(e);
      w.append_profile(sample(i));
    }
    w.finalize();
  };
  const fs::path full = scratch("blocks_full.h5"), part = scratch("blocks_part.h5");
  write(full, 150);
  write(part, 100);
  const auto d = storage::read_profiles(full);
  REQUIRE(d.profiles.size() == 150);
  CHECK(d.meta.flow_start_step == 7);
  CHECK(same(d.profiles[149].profile, sample(149).profile));
  CHECK(d.kinetic_energy[149].translational == energy_sample(149).translational);
  // Truncating the long file to the short one's samples gives the short one's bytes.
  storage::truncate_profiles(full, 99 * 10);
  CHECK(storage::read_profiles(full).profiles.size() == 100);
  CHECK(storage::read_profiles(full).kinetic_energy.size() == 100);
  CHECK(bytes_of(full) == bytes_of(part));
}

TEST_CASE("a run killed without closing its file keeps every flushed sample",
          "[observables][profiles_h5]") {
  const fs::path path = scratch("killed.h5");
  fs::remove(path);
  const pid_t child = fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    // The "run": appends and then dies at once, no destructor, no H5Fclose, no atexit.
    SegregationNormalizer norm;
    auto w = storage::ProfilesWriter::create(path, run_meta());
    for (int i = 0; i < 3; ++i) {
      w.append_kinetic_energy(energy_sample(i));
      w.append_profile(profile_sample(i, norm));
    }
    _exit(0);
  }
  int status = 0;
  REQUIRE(waitpid(child, &status, 0) == child);
  REQUIRE(WIFEXITED(status));
  const auto d = storage::read_profiles(path);
  REQUIRE(d.profiles.size() == 3);
  REQUIRE(d.kinetic_energy.size() == 3);
  SegregationNormalizer norm;
  for (int i = 0; i < 3; ++i) CHECK(same(d.profiles[i].profile, profile_sample(i, norm).profile));
  auto w = storage::ProfilesWriter::resume(path, profile_step(1));
  CHECK(w.profile_count() == 2);
}

TEST_CASE("a sample half-written by a killed run is dropped", "[observables][profiles_h5]") {
  const fs::path path = scratch("partial.h5");
  SegregationNormalizer norm;
  {
    auto w = storage::ProfilesWriter::create(path, run_meta());
    for (int i = 0; i < 3; ++i) w.append_profile(profile_sample(i, norm));
  }
  {
    // The kill came after phi of a fourth sample was extended, before the rest.
    const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    REQUIRE(f >= 0);
    const hid_t ds = H5Dopen2(f, "profiles/phi", H5P_DEFAULT);
    const hsize_t dims[2] = {4, run_grid().grid().count};
    CHECK(H5Dset_extent(ds, dims) >= 0);
    H5Dclose(ds);
    H5Fclose(f);
  }
  CHECK(storage::read_profiles(path).profiles.size() == 3);
  {
    auto w = storage::ProfilesWriter::open(path);
    CHECK(w.profile_count() == 3);
    w.append_profile(profile_sample(3, norm));
  }
  const auto d = storage::read_profiles(path);
  REQUIRE(d.profiles.size() == 4);
  CHECK(d.profiles[3].step == profile_step(3));
  CHECK(same(d.profiles[3].profile, profile_sample(3, norm).profile));
}

TEST_CASE("a resumed run's file equals an uninterrupted run's file", "[observables][profiles_h5]") {
  const fs::path whole = scratch("uninterrupted.h5"), resumed = scratch("resumed.h5");
  {
    SegregationNormalizer norm;
    auto w = storage::ProfilesWriter::create(whole, run_meta());
    run_samples(w, norm, 0, profile_step(kProfiles - 1));
    finish(w, whole);
  }
  const std::uint64_t checkpoint = profile_step(6) + 3000;  // between profile samples
  {
    // The interrupted run got past its last checkpoint and was killed mid-way.
    SegregationNormalizer norm;
    auto w = storage::ProfilesWriter::create(resumed, run_meta());
    run_samples(w, norm, 0, profile_step(8) + 10000);
  }  // no finalize: what a kill leaves (the destructor only closes handles)
  {
    const storage::ProfilesData killed = storage::read_profiles(resumed);
    CHECK(killed.profiles.size() == 9);
    CHECK(killed.kinetic_energy.size() ==
          static_cast<std::size_t>((profile_step(8) + 10000) / 500 + 1));
  }
  {
    auto w = storage::ProfilesWriter::resume(resumed, checkpoint);
    CHECK(w.profile_count() == 7);
    CHECK(w.kinetic_energy_count() == checkpoint / 500 + 1);
    SegregationNormalizer norm{w.segregation_reference()};
    REQUIRE(norm.reference.has_value());
    run_samples(w, norm, checkpoint + 1, profile_step(kProfiles - 1));
    finish(w, resumed);
  }
  CHECK(bytes_of(resumed) == bytes_of(whole));
}

TEST_CASE("a reopened file appends after its samples", "[observables][profiles_h5]") {
  const fs::path path = scratch("reopen.h5");
  SegregationNormalizer norm;
  {
    auto w = storage::ProfilesWriter::create(path, run_meta());
    w.append_profile(profile_sample(0, norm));
  }
  {
    auto w = storage::ProfilesWriter::open(path);
    CHECK(w.profile_count() == 1);
    CHECK(w.meta().run_id == run_meta().run_id);
    w.append_profile(profile_sample(1, norm));
    w.append_kinetic_energy(energy_sample(0));
  }
  const auto d = storage::read_profiles(path);
  CHECK(d.profiles.size() == 2);
  CHECK(d.profiles[1].step == profile_step(1));
  CHECK(d.kinetic_energy.size() == 1);
  // A summary without bursts or g_cc writes and reads back as such.
  {
    auto w = storage::ProfilesWriter::open(path);
    SummaryOptions o;
    o.dt = kDt;
    w.write_summary(summarize(d.profiles, d.kinetic_energy, o));
    CHECK_THROWS_AS(w.write_summary(summarize(d.profiles, d.kinetic_energy, o)),
                    storage::ProfilesError);
    w.finalize();
  }
  const auto e = storage::read_profiles(path);
  REQUIRE(e.summary.has_value());
  CHECK(e.summary->bursts.empty());
  CHECK_FALSE(e.summary->rdf.has_value());
  CHECK(e.summary->samples == 2);
}

TEST_CASE("the profile file reads back with h5py", "[observables][profiles_h5]") {
  if (std::system("/usr/bin/python3 -c 'import h5py' > /dev/null 2>&1") != 0)
    CHUTE_MISSING_TOOL("/usr/bin/python3 lacks h5py (apt install python3-h5py)");
  const fs::path path = scratch("python.h5");
  {
    SegregationNormalizer norm;
    auto w = storage::ProfilesWriter::create(path, run_meta());
    run_samples(w, norm, 0, profile_step(kProfiles - 1));
    finish(w, path);
  }
  const std::string cmd = std::string("/usr/bin/python3 ") + CHUTE_SOURCE_DIR +
                          "/tests/check_profiles_h5.py --require-summary '" + path.string() + "'";
  CHECK(std::system(cmd.c_str()) == 0);
}
