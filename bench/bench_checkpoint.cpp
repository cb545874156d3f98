// Checkpoint write/read throughput and size on disk, for states shaped like a real pile.
//
//   bench_checkpoint [--dir DIR] [--level L] [--workers W] [--repeat R] [N ...]
//
// For each particle count N (default 100000 and 1000000) it builds a state (positions in a
// box, small velocities and spins, weight-sized forces, three pair histories per particle
// as in a packing of coordination 6, a few wall histories), then times
//   write: encode + zstd + write + fsync + rename + directory fsync (ObjectStore::put)
//   read:  read + zstd decompress + SHA-256 verify + decode (read_checkpoint)
// and prints MB/s of raw (uncompressed message) bytes and bytes per particle on disk.
// The lines starting with "RESULT" are for bench/checkpoint_vs_lammps.sh.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "storage/checkpoint.hpp"
#include "storage/object_store.hpp"

using namespace chute;
namespace fs = std::filesystem;

namespace {

// SplitMix64; the benchmark only needs varied, reproducible bits.
struct Rng {
  std::uint64_t s;
  std::uint64_t next() {
    std::uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform(double lo, double hi) {
    return lo + (hi - lo) * static_cast<double>(next() >> 11) * 0x1.0p-53;
  }
  // Roughly normal (sum of uniforms), enough for velocity-like values.
  double normal(double sigma) {
    double sum = 0;
    for (int i = 0; i < 4; ++i) sum += uniform(-1, 1);
    return sigma * sum * 0.8660254037844386;
  }
};

core::State pile(std::size_t n, std::uint64_t seed) {
  Rng rng{seed};
  core::State s;
  // A bed about 20 fine diameters deep at packing fraction ~0.6 of mixed sizes.
  const double depth = 20.0;
  const double area = static_cast<double>(n) * 1.2 / depth;
  s.box = {std::sqrt(2.0 * area), std::sqrt(area / 2.0)};
  s.step = 4000000;
  auto& p = s.particles;
  p.reserve(n);
  for (std::size_t k = 0; k < n; ++k) {
    const bool coarse = rng.next() % 2 == 0;
    const double r = (coarse ? 1.0 : 0.5) * rng.uniform(0.9, 1.1);
    const core::Vec3 x(rng.uniform(0, s.box.lx), rng.uniform(0, s.box.ly), rng.uniform(0, depth));
    const bool base = x.z() < 0.4;
    const std::size_t i = p.add(k, coarse ? core::Species::coarse : core::Species::fine, base, r,
                                core::sphere_mass(r), x);
    if (base) continue;
    const double vx = 0.5 * x.z();  // shear flow down the slope
    p.velocity[i] = {vx + rng.normal(0.05), rng.normal(0.05), rng.normal(0.05)};
    p.angular_velocity[i] = {rng.normal(0.3), rng.normal(0.3), rng.normal(0.3)};
    p.force[i] = {rng.normal(2.0), rng.normal(2.0), -p.mass[i] + rng.normal(2.0)};
    p.torque[i] = {rng.normal(0.2), rng.normal(0.2), rng.normal(0.2)};
    p.image_x[i] = static_cast<std::int32_t>(vx * 0.1 * rng.uniform(0, 1));
  }
  // Ids follow construction order (layer by layer), so touching partners have nearby ids
  // plus a spread; three partners per particle is half of coordination 6.
  const std::size_t row = static_cast<std::size_t>(s.box.lx);
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t offsets[3] = {1 + rng.next() % 3, row + rng.next() % 5,
                                    row * static_cast<std::size_t>(s.box.ly) + rng.next() % 9};
    for (std::size_t d : offsets) {
      if (k + d >= n) continue;
      s.pair_history.push_back({k, k + d, {rng.normal(1e-4), rng.normal(1e-4), rng.normal(1e-5)}});
    }
    if (p.frozen[k] && rng.next() % 2 == 0) {
      s.wall_history.push_back({k, {rng.normal(1e-4), rng.normal(1e-4), 0.0}});
    }
  }
  s.canonicalize();
  return s;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  fs::path dir = fs::temp_directory_path();
  storage::ZstdOptions zstd;
  int repeat = 3;
  std::vector<std::size_t> counts;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--dir" && i + 1 < argc) {
      dir = argv[++i];
    } else if (arg == "--level" && i + 1 < argc) {
      zstd.level = std::atoi(argv[++i]);
    } else if (arg == "--workers" && i + 1 < argc) {
      zstd.workers = std::atoi(argv[++i]);
    } else if (arg == "--repeat" && i + 1 < argc) {
      repeat = std::max(1, std::atoi(argv[++i]));
    } else if (!arg.empty() && arg[0] != '-') {
      counts.push_back(static_cast<std::size_t>(std::atof(arg.c_str())));
    } else {
      std::fprintf(stderr, "usage: %s [--dir DIR] [--level L] [--workers W] [--repeat R] [N ...]\n",
                   argv[0]);
      return 2;
    }
  }
  if (counts.empty()) counts = {100000, 1000000};

  const fs::path root = dir / ("chute-bench-checkpoint-" + std::to_string(::getpid()));
  storage::ObjectStore store(root / "objects", zstd);
  std::printf("zstd level %d, %d workers, store %s, best and median of %d\n", zstd.level,
              zstd.workers, root.c_str(), repeat);
  std::printf("%9s %10s %9s | %8s %8s %8s | %8s %8s %8s\n", "particles", "raw MB", "disk B/p",
              "encode s", "write s", "MB/s", "read s", "decode s", "MB/s");
  for (std::size_t n : counts) {
    core::State state = pile(n, 42);
    std::vector<double> encode_s, write_s, read_s, decode_s;
    std::size_t raw_bytes = 0, disk_bytes = 0;
    for (int r = 0; r < repeat; ++r) {
      state.step += 1;  // a new object each time: a repeated put would be a no-op
      auto t0 = std::chrono::steady_clock::now();
      const storage::ByteBuffer bytes =
          storage::encode_checkpoint({state, /*flow_start_step=*/0});
      encode_s.push_back(seconds_since(t0));
      const std::string address = store.put(bytes);
      write_s.push_back(seconds_since(t0));
      raw_bytes = bytes.size();
      disk_bytes = fs::file_size(store.path_of(address));

      t0 = std::chrono::steady_clock::now();
      const storage::ByteBuffer back = store.get(address, "checkpoint");
      const double got = seconds_since(t0);
      const core::State decoded = storage::decode_checkpoint(back).state;
      read_s.push_back(seconds_since(t0));
      decode_s.push_back(read_s.back() - got);
      if (decoded.particles.size() != n || decoded.step != state.step) {
        std::fprintf(stderr, "round trip failed\n");
        return 1;
      }
      fs::remove(store.path_of(address));
    }
    const double mb = static_cast<double>(raw_bytes) / 1e6;
    const double per_particle = static_cast<double>(disk_bytes) / static_cast<double>(n);
    const double wbest = *std::min_element(write_s.begin(), write_s.end());
    const double rbest = *std::min_element(read_s.begin(), read_s.end());
    std::printf("%9zu %10.1f %9.1f | %8.3f %8.3f %8.0f | %8.3f %8.3f %8.0f   (best)\n", n, mb,
                per_particle, *std::min_element(encode_s.begin(), encode_s.end()), wbest,
                mb / wbest, rbest, *std::min_element(decode_s.begin(), decode_s.end()), mb / rbest);
    std::printf("%9s %10s %9s | %8.3f %8.3f %8.0f | %8.3f %8.3f %8.0f   (median)\n", "", "", "",
                median(encode_s), median(write_s), mb / median(write_s), median(read_s),
                median(decode_s), mb / median(read_s));
    std::printf(
        "RESULT particles=%zu pairs=%zu raw_bytes=%zu disk_bytes=%zu bytes_per_particle=%.1f "
        "write_s=%.3f read_s=%.3f\n",
        n, state.pair_history.size(), raw_bytes, disk_bytes, per_particle, median(write_s),
        median(read_s));
    std::fflush(stdout);
  }
  std::error_code ec;
  fs::remove_all(root, ec);
  return 0;
}
