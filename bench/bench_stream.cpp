// The machine's own memory bandwidth, for the engine's roofline (README "Performance").
//
//   bench_stream [--mib 256] [--reps 10] [--threads 1,2]
//
// STREAM-style copy (a = b: 16 bytes per element) and triad (a = b + s c: 24 bytes) over
// arrays far larger than the caches, and the same over a working set of the size the
// engine touches per step at 2-4e4 particles (--small-mib, default 8), which on most
// machines is served from the last-level cache. Each figure is the best of --reps
// repetitions (the usual STREAM convention: the best run is the one least disturbed by
// other work). Bytes are counted as the loop's loads and stores; write-allocate traffic
// is not counted, as in STREAM.
//   RESULT kernel=triad threads=1 mib=256 gbps=21.3
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

namespace {

struct Options {
  double mib = 256;
  double small_mib = 8;
  int reps = 10;
  std::vector<int> threads{1, 2};
};

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) {
      std::fprintf(stderr, "bench_stream: missing value after %s\n", a.c_str());
      std::exit(2);
    }
    const std::string v = argv[++i];
    if (a == "--mib")
      o.mib = std::stod(v);
    else if (a == "--small-mib")
      o.small_mib = std::stod(v);
    else if (a == "--reps")
      o.reps = std::stoi(v);
    else if (a == "--threads") {
      o.threads.clear();
      std::stringstream list(v);
      for (std::string t; std::getline(list, t, ',');) o.threads.push_back(std::stoi(t));
    } else {
      std::fprintf(stderr,
                   "usage: bench_stream [--mib M] [--small-mib M] [--reps R] [--threads 1,2]\n");
      std::exit(2);
    }
  }
  return o;
}

// Best bandwidth in GB/s (1e9 bytes/s) of `reps` passes of the kernel over arrays of n
// doubles, each thread over its own contiguous block (first touched by that thread).
double measure(bool triad, std::size_t n, int reps, int threads) {
  std::vector<double> a(n), b(n), c(n);
#pragma omp parallel for schedule(static) num_threads(threads)
  for (std::size_t k = 0; k < n; ++k) {
    a[k] = 0.0;
    b[k] = 1.0;
    c[k] = 2.0;
  }
  const double s = 3.0;
  double best = 0.0;
  for (int r = 0; r < reps; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    if (triad) {
#pragma omp parallel for schedule(static) num_threads(threads)
      for (std::size_t k = 0; k < n; ++k) a[k] = b[k] + s * c[k];
    } else {
#pragma omp parallel for schedule(static) num_threads(threads)
      for (std::size_t k = 0; k < n; ++k) a[k] = b[k];
    }
    const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double bytes = static_cast<double>(n) * sizeof(double) * (triad ? 3.0 : 2.0);
    best = std::max(best, bytes / sec / 1e9);
  }
  // keep the stores observable
  if (a[n / 2] == -1.0) std::printf("#\n");
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  for (const double mib : {o.mib, o.small_mib}) {
    // three arrays share the working set
    const std::size_t n = static_cast<std::size_t>(mib * 1024 * 1024 / 3 / sizeof(double));
    // small working sets are timed over more passes, so each repetition lasts long enough
    const int reps = mib < 64 ? o.reps * 10 : o.reps;
    for (int t : o.threads)
      for (const bool triad : {false, true})
        std::printf("RESULT kernel=%s threads=%d mib=%g gbps=%.2f\n", triad ? "triad" : "copy", t,
                    mib, measure(triad, n, reps, t));
  }
  return 0;
}
