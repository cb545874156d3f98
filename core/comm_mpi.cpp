#include "core/comm_mpi.hpp"

#include <mpi.h>
#include <sched.h>

#include <chrono>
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

// The tag of a failure notice on the notice communicator (the only messages on it).
constexpr int kFailureTag = 1;
// The tag of the neighbour exchanges on their own communicator (the only messages on it).
// Messages between two ranks with one tag on one communicator are received in the order
// they were sent, so consecutive exchanges never mix, even when a rank runs ahead.
constexpr int kPeerTag = 2;

// Adds the wall-clock time of its scope to a counter: the time a rank spends in
// communication, waiting for slower peers included.
class CommTimer {
 public:
  explicit CommTimer(std::uint64_t& total) : total_(total), start_(std::chrono::steady_clock::now()) {}
  ~CommTimer() {
    total_ += static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                              std::chrono::steady_clock::now() - start_)
                                              .count());
  }
  CommTimer(const CommTimer&) = delete;
  CommTimer& operator=(const CommTimer&) = delete;

 private:
  std::uint64_t& total_;
  std::chrono::steady_clock::time_point start_;
};

// Every collective is started non-blocking and waited for by wait(), which also looks for
// a failure notice from another rank: a rank that throws in the middle of a step stops
// taking part, and without the notice its peers would wait in the collective forever (and
// the leader could never record why). The bytes moved and their order are those of the
// blocking calls, so nothing the engine computes changes.
class MpiComm final : public Comm {
 public:
  MpiComm() {
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
    // notices travel apart from the engine's collectives, so they never match one
    check(MPI_Comm_dup(MPI_COMM_WORLD, &notices_), "Comm_dup");
    MPI_Comm_set_errhandler(notices_, MPI_ERRORS_RETURN);
    // neighbour messages apart from the collectives and the notices
    check(MPI_Comm_dup(MPI_COMM_WORLD, &peers_), "Comm_dup");
    MPI_Comm_set_errhandler(peers_, MPI_ERRORS_RETURN);
  }
  int rank() const override { return rank_; }
  int size() const override { return size_; }

  std::vector<std::string> exchange(const std::vector<std::string>& send) override {
    if (static_cast<int>(send.size()) != size_)
      throw std::logic_error("exchange needs one buffer per rank");
    usable();
    const CommTimer timer(counters_.nanoseconds);
    std::vector<int> scount(size_), rcount(size_), sdisp(size_), rdisp(size_);
    std::string sbuf;
    for (int r = 0; r < size_; ++r) {
      sdisp[r] = as_count(sbuf.size());
      scount[r] = as_count(send[r].size());
      sbuf += send[r];
      if (r != rank_) counters_.exchange_bytes += send[r].size();
    }
    ++counters_.exchanges;
    ++counters_.all_to_all;
    counters_.messages += 2 * static_cast<std::uint64_t>(size_ - 1);
    MPI_Request req;
    check(MPI_Ialltoall(scount.data(), 1, MPI_INT, rcount.data(), 1, MPI_INT, MPI_COMM_WORLD,
                        &req),
          "Ialltoall");
    wait(req, "Alltoall");
    std::size_t total = 0;
    for (int r = 0; r < size_; ++r) {
      rdisp[r] = as_count(total);
      total += static_cast<std::size_t>(rcount[r]);
    }
    std::string rbuf(total, '\0');
    check(MPI_Ialltoallv(sbuf.data(), scount.data(), sdisp.data(), MPI_BYTE, rbuf.data(),
                         rcount.data(), rdisp.data(), MPI_BYTE, MPI_COMM_WORLD, &req),
          "Ialltoallv");
    wait(req, "Alltoallv");
    std::vector<std::string> out(size_);
    for (int r = 0; r < size_; ++r) out[r] = rbuf.substr(rdisp[r], rcount[r]);
    return out;
  }

  void exchange_peers(const std::vector<int>& peers, const std::vector<std::string>& send,
                      std::vector<std::string>& recv, bool sizes_known) override {
    if (sizes_known) {
      begin_exchange_peers(peers, send, recv);
      finish_exchange_peers();
      return;
    }
    const CommTimer timer(counters_.nanoseconds);
    post_peers(peers, send, recv, false);
    receive_sized_by_sender(peers, recv);
    wait_peers();
  }

  void begin_exchange_peers(const std::vector<int>& peers, const std::vector<std::string>& send,
                            std::vector<std::string>& recv) override {
    const CommTimer timer(counters_.nanoseconds);
    if (recv.size() != peers.size()) throw std::logic_error("exchange_peers needs one buffer per peer");
    post_peers(peers, send, recv, true);
    pending_recv_ = &recv;
  }

  void progress_exchange_peers() override {
    if (!pending_recv_) return;
    const CommTimer timer(counters_.nanoseconds);
    test_peers();
  }

  void finish_exchange_peers() override {
    if (!pending_recv_) return;
    const CommTimer timer(counters_.nanoseconds);
    std::vector<std::string>& recv = *pending_recv_;
    pending_recv_ = nullptr;
    wait_peers();
    const std::size_t n = recv.size();
    for (std::size_t i = 0; i < n; ++i) {
      int got = 0;
      MPI_Get_count(&statuses_[n + i], MPI_BYTE, &got);
      if (static_cast<std::size_t>(got) != recv[i].size())
        throw std::runtime_error("a neighbour exchange of another size than expected");
    }
  }

  std::uint64_t max(std::uint64_t value) override {
    usable();
    const CommTimer timer(counters_.nanoseconds);
    ++counters_.reductions;
    std::uint64_t out = 0;
    MPI_Request req;
    check(MPI_Iallreduce(&value, &out, 1, MPI_UINT64_T, MPI_MAX, MPI_COMM_WORLD, &req),
          "Iallreduce");
    wait(req, "Allreduce");
    return out;
  }

  void sum(std::vector<std::uint64_t>& values) override {
    usable();
    const CommTimer timer(counters_.nanoseconds);
    ++counters_.reductions;
    MPI_Request req;
    check(MPI_Iallreduce(MPI_IN_PLACE, values.data(), as_count(values.size()), MPI_UINT64_T,
                         MPI_SUM, MPI_COMM_WORLD, &req),
          "Iallreduce");
    wait(req, "Allreduce");
  }

  // Not timed: a follower waits here between the leader's calls, which is idle time
  // (the leader's I/O), not communication.
  void broadcast(std::string& bytes, int root) override {
    usable();
    std::uint64_t n = bytes.size();
    MPI_Request req;
    check(MPI_Ibcast(&n, 1, MPI_UINT64_T, root, MPI_COMM_WORLD, &req), "Ibcast");
    wait(req, "Bcast");
    bytes.resize(n);
    if (rank_ == root) counters_.broadcast_bytes += n * static_cast<std::uint64_t>(size_ - 1);
    check(MPI_Ibcast(bytes.data(), as_count(n), MPI_BYTE, root, MPI_COMM_WORLD, &req), "Ibcast");
    wait(req, "Bcast");
  }

  std::vector<std::string> gather(const std::string& bytes, int root) override {
    usable();
    const CommTimer timer(counters_.nanoseconds);
    const int n = as_count(bytes.size());
    if (rank_ != root) counters_.gather_bytes += bytes.size();
    std::vector<int> counts(rank_ == root ? size_ : 0), disp(counts.size());
    MPI_Request req;
    check(MPI_Igather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, root, MPI_COMM_WORLD, &req),
          "Igather");
    wait(req, "Gather");
    std::string all;
    if (rank_ == root) {
      std::size_t total = 0;
      for (int r = 0; r < size_; ++r) {
        disp[r] = as_count(total);
        total += static_cast<std::size_t>(counts[r]);
      }
      all.resize(total);
    }
    check(MPI_Igatherv(bytes.data(), n, MPI_BYTE, all.data(), counts.data(), disp.data(),
                       MPI_BYTE, root, MPI_COMM_WORLD, &req),
          "Igatherv");
    wait(req, "Gatherv");
    std::vector<std::string> out;
    if (rank_ == root)
      for (int r = 0; r < size_; ++r) out.push_back(all.substr(disp[r], counts[r]));
    return out;
  }

  [[noreturn]] void abort(const std::string& why, int code) override {
    std::fprintf(stderr, "chute: rank %d: %s\n", rank_, why.c_str());
    std::fflush(stderr);
    MPI_Abort(MPI_COMM_WORLD, code);
    std::abort();
  }

  void fail(const std::string& why) override {
    if (broken_) return;
    broken_ = true;
    failure_ = why;
    // Small messages, sent eagerly; the requests are freed unwaited (the text stays alive
    // in failure_ until the job ends), so a peer that never receives cannot block us.
    for (int r = 0; r < size_; ++r) {
      if (r == rank_) continue;
      MPI_Request req;
      if (MPI_Isend(failure_.data(), as_count(failure_.size()), MPI_CHAR, r, kFailureTag,
                    notices_, &req) == MPI_SUCCESS)
        MPI_Request_free(&req);
    }
  }

  bool broken() const override { return broken_; }

 private:
  // Posts the sends to peers[i] (requests_[i]) and, if the sizes are known, the receives
  // from them (requests_[n + i]).
  void post_peers(const std::vector<int>& peers, const std::vector<std::string>& send,
                  std::vector<std::string>& recv, bool sizes_known) {
    const std::size_t n = peers.size();
    if (send.size() != n) throw std::logic_error("exchange_peers needs one buffer per peer");
    if (pending_recv_) throw std::logic_error("a neighbour exchange is already in flight");
    for (int r : peers)
      if (r == rank_ || r < 0 || r >= size_) throw std::logic_error("a peer out of range");
    usable();
    recv.resize(n);
    ++counters_.exchanges;
    counters_.messages += n;
    requests_.assign(2 * n, MPI_REQUEST_NULL);
    statuses_.resize(2 * n);
    peers_done_ = false;
    if (sizes_known)
      for (std::size_t i = 0; i < n; ++i)
        check(MPI_Irecv(recv[i].data(), as_count(recv[i].size()), MPI_BYTE, peers[i], kPeerTag,
                        peers_, &requests_[n + i]),
              "Irecv");
    for (std::size_t i = 0; i < n; ++i) {
      counters_.exchange_bytes += send[i].size();
      // MPI_Isend does not write the buffer; the cast only meets the C signature
      check(MPI_Isend(const_cast<char*>(send[i].data()), as_count(send[i].size()), MPI_BYTE,
                      peers[i], kPeerTag, peers_, &requests_[i]),
            "Isend");
    }
  }

  // Whether every posted request has completed (once true, its statuses stay as they were:
  // a completed request is null, and testing it again would blank its status).
  bool test_peers() {
    if (peers_done_) return true;
    int done = 0;
    check(MPI_Testall(as_count(requests_.size()), requests_.data(), &done, statuses_.data()),
          "Testall");
    peers_done_ = done != 0;
    return peers_done_;
  }

  // Waits for every posted request, looking for failure notices meanwhile.
  void wait_peers() {
    for (unsigned spins = 0; !test_peers(); ++spins) {
      take_notice();
      if (spins > 100) sched_yield();
    }
  }

  void usable() const {
    if (broken_) throw PeerFailed(failure_);
  }

  // Waits for `req`; throws PeerFailed as soon as another rank's failure notice is here.
  // (The request is left pending then: the ranks are out of step and the job will end.)
  void wait(MPI_Request& req, const char* what) {
    for (unsigned spins = 0;; ++spins) {
      int done = 0;
      check(MPI_Test(&req, &done, MPI_STATUS_IGNORE), what);
      if (done) return;
      take_notice();
      // waiting ranks give their core away (an oversubscribed or shared machine)
      if (spins > 100) sched_yield();
    }
  }

  void take_notice() {
    int flag = 0;
    MPI_Status st;
    check(MPI_Iprobe(MPI_ANY_SOURCE, kFailureTag, notices_, &flag, &st), "Iprobe");
    if (!flag) return;
    int n = 0;
    MPI_Get_count(&st, MPI_CHAR, &n);
    std::string text(static_cast<std::size_t>(n), '\0');
    check(MPI_Recv(text.data(), n, MPI_CHAR, st.MPI_SOURCE, kFailureTag, notices_,
                   MPI_STATUS_IGNORE),
          "Recv");
    broken_ = true;
    failure_ = text;
    throw PeerFailed(failure_);
  }

  // Matches each peer's message as it arrives (a matched probe, so no other receive can
  // take it), sizes its buffer and starts the receive into requests_[n + i].
  void receive_sized_by_sender(const std::vector<int>& peers, std::vector<std::string>& recv) {
    const std::size_t n = peers.size();
    std::size_t left = n;
    std::vector<char> matched(n, 0);
    for (unsigned spins = 0; left > 0; ++spins) {
      for (std::size_t i = 0; i < n; ++i) {
        if (matched[i]) continue;
        int flag = 0;
        MPI_Message msg;
        MPI_Status st;
        check(MPI_Improbe(peers[i], kPeerTag, peers_, &flag, &msg, &st), "Improbe");
        if (!flag) continue;
        int count = 0;
        MPI_Get_count(&st, MPI_BYTE, &count);
        recv[i].resize(static_cast<std::size_t>(count));
        check(MPI_Imrecv(recv[i].data(), count, MPI_BYTE, &msg, &requests_[n + i]), "Imrecv");
        matched[i] = 1;
        --left;
      }
      if (left == 0) break;
      take_notice();
      if (spins > 100) sched_yield();
    }
  }

  int rank_ = 0, size_ = 1;
  MPI_Comm peers_ = MPI_COMM_NULL;
  std::vector<MPI_Request> requests_;
  std::vector<MPI_Status> statuses_;
  bool peers_done_ = false;  // the posted requests completed (their statuses are kept)
  // the receive buffers of a begin_exchange_peers not yet finished
  std::vector<std::string>* pending_recv_ = nullptr;
  MPI_Comm notices_ = MPI_COMM_NULL;
  bool broken_ = false;
  std::string failure_;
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
