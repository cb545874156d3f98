#include "core/comm_mpi.hpp"

#include <mpi.h>

#include <cstdio>
#include <cstdlib>
#include <limits>
#include <stdexcept>

namespace chute::core {

namespace {

void check(int code, const char* what) {
  if (code == MPI_SUCCESS) return;
  char text[MPI_MAX_ERROR_STRING];
  int len = 0;
  MPI_Error_string(code, text, &len);
  throw std::runtime_error(std::string("MPI ") + what + " failed: " + std::string(text, len));
}

int as_count(std::size_t n) {
  if (n > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw std::length_error("a message of more than 2 GiB between two ranks");
  return static_cast<int>(n);
}

class MpiComm final : public Comm {
 public:
  MpiComm() {
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
  }
  int rank() const override { return rank_; }
  int size() const override { return size_; }

  std::vector<std::string> exchange(const std::vector<std::string>& send) override {
    if (static_cast<int>(send.size()) != size_)
      throw std::logic_error("exchange needs one buffer per rank");
    std::vector<int> scount(size_), rcount(size_), sdisp(size_), rdisp(size_);
    std::string sbuf;
    for (int r = 0; r < size_; ++r) {
      sdisp[r] = as_count(sbuf.size());
      scount[r] = as_count(send[r].size());
      sbuf += send[r];
    }
    check(MPI_Alltoall(scount.data(), 1, MPI_INT, rcount.data(), 1, MPI_INT, MPI_COMM_WORLD),
          "Alltoall");
    std::size_t total = 0;
    for (int r = 0; r < size_; ++r) {
      rdisp[r] = as_count(total);
      total += static_cast<std::size_t>(rcount[r]);
    }
    std::string rbuf(total, '\0');
    check(MPI_Alltoallv(sbuf.data(), scount.data(), sdisp.data(), MPI_BYTE, rbuf.data(),
                        rcount.data(), rdisp.data(), MPI_BYTE, MPI_COMM_WORLD),
          "Alltoallv");
    std::vector<std::string> out(size_);
    for (int r = 0; r < size_; ++r) out[r] = rbuf.substr(rdisp[r], rcount[r]);
    return out;
  }

  std::uint64_t max(std::uint64_t value) override {
    std::uint64_t out = 0;
    check(MPI_Allreduce(&value, &out, 1, MPI_UINT64_T, MPI_MAX, MPI_COMM_WORLD), "Allreduce");
    return out;
  }

  void sum(std::vector<std::uint64_t>& values) override {
    check(MPI_Allreduce(MPI_IN_PLACE, values.data(), as_count(values.size()), MPI_UINT64_T,
                        MPI_SUM, MPI_COMM_WORLD),
          "Allreduce");
  }

  void broadcast(std::string& bytes, int root) override {
    std::uint64_t n = bytes.size();
    check(MPI_Bcast(&n, 1, MPI_UINT64_T, root, MPI_COMM_WORLD), "Bcast");
    bytes.resize(n);
    check(MPI_Bcast(bytes.data(), as_count(n), MPI_BYTE, root, MPI_COMM_WORLD), "Bcast");
  }

  std::vector<std::string> gather(const std::string& bytes, int root) override {
    const int n = as_count(bytes.size());
    std::vector<int> counts(rank_ == root ? size_ : 0), disp(counts.size());
    check(MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, root, MPI_COMM_WORLD), "Gather");
    std::string all;
    if (rank_ == root) {
      std::size_t total = 0;
      for (int r = 0; r < size_; ++r) {
        disp[r] = as_count(total);
        total += static_cast<std::size_t>(counts[r]);
      }
      all.resize(total);
    }
    check(MPI_Gatherv(bytes.data(), n, MPI_BYTE, all.data(), counts.data(), disp.data(), MPI_BYTE,
                      root, MPI_COMM_WORLD),
          "Gatherv");
    std::vector<std::string> out;
    if (rank_ == root)
      for (int r = 0; r < size_; ++r) out.push_back(all.substr(disp[r], counts[r]));
    return out;
  }

  [[noreturn]] void abort(const std::string& why) override {
    std::fprintf(stderr, "chute: rank %d: fatal: %s\n", rank_, why.c_str());
    std::fflush(stderr);
    MPI_Abort(MPI_COMM_WORLD, 70);
    std::abort();
  }

 private:
  int rank_ = 0, size_ = 1;
};

}  // namespace

bool launched_by_mpi() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"})
    if (std::getenv(name)) return true;
  return false;
}

std::shared_ptr<Comm> start_mpi(int* argc, char*** argv) {
  int provided = 0;
  check(MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided), "Init_thread");
  MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
  return std::make_shared<MpiComm>();
}

void finish_mpi() {
  int finalized = 0;
  MPI_Finalized(&finalized);
  if (!finalized) MPI_Finalize();
}

}  // namespace chute::core
