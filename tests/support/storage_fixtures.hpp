// Shared helpers for the storage tests: scratch directories, byte-exact snapshots of a
// directory tree, and hand-built states with varied (but reproducible) values.
#pragma once

#include <stdlib.h>
#include <sys/stat.h>

#include <bit>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>

#include "core/state.hpp"

namespace chute::test {

namespace fs = std::filesystem;

// A fresh directory under the system temp dir, removed (with contents) on destruction.
class ScratchDir {
 public:
  ScratchDir() {
    std::string pattern = (fs::temp_directory_path() / "chute-storage-test-XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = pattern;
  }
  ~ScratchDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

inline std::string read_file(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

// Replaces a file's bytes even if it is read-only (objects are stored 0444).
inline void overwrite_file(const fs::path& file, const std::string& bytes) {
  const auto perms = fs::status(file).permissions();
  fs::permissions(file, fs::perms::owner_write, fs::perm_options::add);
  {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out << bytes;
  }
  fs::permissions(file, perms);
}

// Every entry under root (relative path -> "dir", or "file <mode> " + contents), so two
// snapshots compare equal iff names, kinds, permissions and bytes all agree.
inline std::map<std::string, std::string> snapshot_tree(const fs::path& root) {
  std::map<std::string, std::string> tree;
  for (const auto& entry : fs::recursive_directory_iterator(root)) {
    const std::string rel = fs::relative(entry.path(), root).string();
    if (entry.is_directory()) {
      tree[rel] = "dir";
    } else {
      const auto mode = static_cast<unsigned>(entry.status().permissions());
      tree[rel] = "file " + std::to_string(mode) + " " + read_file(entry.path());
    }
  }
  return tree;
}

// SplitMix64: a tiny reproducible generator (no std distributions, whose output varies
// between standard libraries).
class TestRng {
 public:
  explicit TestRng(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform(double lo, double hi) {
    return lo + (hi - lo) * static_cast<double>(next() >> 11) * 0x1.0p-53;
  }
  core::Vec3 vec(double lo, double hi) {
    return {uniform(lo, hi), uniform(lo, hi), uniform(lo, hi)};
  }

 private:
  std::uint64_t state_;
};

// A canonical state with n particles: ids increasing with gaps, both species, some frozen,
// up to three pair histories per particle and some wall histories, plus a few awkward
// doubles (-0, subnormal, infinity, NaN with payload) that a lossy codec would alter.
inline core::State varied_state(std::size_t n, std::uint64_t seed) {
  TestRng rng(seed);
  core::State s;
  s.step = 1234567 + seed;
  s.box = {20.0 + rng.uniform(0, 1), 10.0 + rng.uniform(0, 1)};
  auto& p = s.particles;
  std::uint64_t id = rng.next() % 100;
  for (std::size_t k = 0; k < n; ++k) {
    id += 1 + rng.next() % 3;
    const bool coarse = rng.next() % 2 == 1;
    const double r = (coarse ? 1.0 : 0.5) * rng.uniform(0.9, 1.1);
    const std::size_t i =
        p.add(id, coarse ? core::Species::coarse : core::Species::fine, rng.next() % 10 == 0, r,
              core::sphere_mass(r),
              {rng.uniform(0, s.box.lx), rng.uniform(0, s.box.ly), rng.uniform(0, 30)});
    p.velocity[i] = rng.vec(-2, 2);
    p.angular_velocity[i] = rng.vec(-5, 5);
    p.force[i] = rng.vec(-100, 100);
    p.torque[i] = rng.vec(-10, 10);
    p.image_x[i] = static_cast<std::int32_t>(rng.next() % 7) - 3;
    p.image_y[i] = static_cast<std::int32_t>(rng.next() % 5) - 2;
  }
  if (n > 0) {
    p.velocity[0] = {-0.0, std::numeric_limits<double>::denorm_min(),
                     std::numeric_limits<double>::infinity()};
    p.angular_velocity[0].x() = std::bit_cast<double>(std::uint64_t{0x7FF8000000012345ull});
  }
  for (std::size_t k = 0; k < n; ++k) {
    std::uint64_t last = 0;
    for (int c = 0; c < 3; ++c) {
      const std::size_t j = k + 1 + rng.next() % 12;
      if (j >= n || p.id[j] <= last) continue;
      last = p.id[j];
      s.pair_history.push_back({p.id[k], p.id[j], rng.vec(-1e-3, 1e-3)});
    }
    if (rng.next() % 8 == 0) s.wall_history.push_back({p.id[k], rng.vec(-1e-3, 1e-3)});
  }
  s.canonicalize();
  return s;
}

}  // namespace chute::test
