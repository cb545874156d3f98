// The network the strong-scaling model (bench/scaling_model.py) is given for "here": MPI
// ping-pong between ranks 0 and 1 over message sizes from 8 B to 2 MiB (powers of 4), under
// `mpirun -np 2 bench_pingpong` (on one machine Open MPI goes through shared memory).
//
//   mpirun -np 2 bench_pingpong [--repeats 2000]
//
// For each size it prints the one-way time (half the best-of-5 mean round trip) and the
// bandwidth it implies, then one line for scripts:
// `RESULT latency_us=... bandwidth_GBps=...`: latency from the 8-byte messages, bandwidth
// from the 2 MiB ones (bytes / (one-way time - latency)). A build without MPI says so and
// exits 2.
#include <cstdio>
#include <cstdlib>
#include <string>

#ifdef CHUTE_WITH_MPI
#include <mpi.h>

#include <algorithm>
#include <vector>

namespace {

// Mean one-way time in seconds of `repeats` round trips of `bytes` between ranks 0 and 1.
double one_way_seconds(std::vector<char>& buffer, int bytes, int repeats, int rank) {
  const int peer = 1 - rank;
  MPI_Barrier(MPI_COMM_WORLD);
  const double start = MPI_Wtime();
  for (int i = 0; i < repeats; ++i) {
    if (rank == 0) {
      MPI_Send(buffer.data(), bytes, MPI_CHAR, peer, 0, MPI_COMM_WORLD);
      MPI_Recv(buffer.data(), bytes, MPI_CHAR, peer, 0, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    } else {
      MPI_Recv(buffer.data(), bytes, MPI_CHAR, peer, 0, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      MPI_Send(buffer.data(), bytes, MPI_CHAR, peer, 0, MPI_COMM_WORLD);
    }
  }
  double elapsed = MPI_Wtime() - start;
  // Both ranks report rank 0's clock, so the best-of below compares like with like.
  MPI_Bcast(&elapsed, 1, MPI_DOUBLE, 0, MPI_COMM_WORLD);
  return elapsed / (2.0 * repeats);
}

}  // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int rank = 0, size = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  int repeats = 2000;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::string(argv[i]) == "--repeats") repeats = std::max(1, std::atoi(argv[i + 1]));
  }
  if (size != 2) {
    if (rank == 0) std::fprintf(stderr, "bench_pingpong: run it on exactly 2 ranks\n");
    MPI_Finalize();
    return 2;
  }
  constexpr int kLargest = 4 << 20;
  std::vector<char> buffer(kLargest, 1);
  double latency = 0.0, largest = 0.0;
  if (rank == 0) std::printf("%10s %14s %12s\n", "bytes", "one-way (us)", "GB/s");
  for (int bytes = 8; bytes <= kLargest; bytes *= 4) {
    // Fewer round trips for the large messages: the time is in the bytes, not the count.
    const int n = std::max(10, bytes >= (1 << 16) ? repeats / 50 : repeats);
    double best = 1e30;
    for (int trial = 0; trial < 5; ++trial) best = std::min(best, one_way_seconds(buffer, bytes, n, rank));
    if (bytes == 8) latency = best;
    largest = best;
    if (rank == 0) std::printf("%10d %14.3f %12.3f\n", bytes, best * 1e6, bytes / best / 1e9);
  }
  // The last size printed: 8 * 4^k, the largest not above kLargest (2 MiB).
  int last = 8;
  while (last * 4 <= kLargest) last *= 4;
  if (rank == 0) {
    std::printf("RESULT latency_us=%.3f bandwidth_GBps=%.3f\n", latency * 1e6,
                last / std::max(largest - latency, 1e-12) / 1e9);
  }
  MPI_Finalize();
  return 0;
}

#else
int main() {
  std::fprintf(stderr, "bench_pingpong: this build has no MPI (CHUTE_WITH_MPI is off)\n");
  return 2;
}
#endif
