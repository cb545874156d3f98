// The transport between the ranks of a domain-decomposed run, reduced to the few
// collectives the engine needs. A serial communicator (one rank) is always available; the
// MPI one (core/comm_mpi.cpp) exists when the build has CHUTE_WITH_MPI.
//
// Every operation is exact: the engine only moves bytes and takes maxima and sums of
// integers across ranks, never floating-point reductions, so nothing depends on the order
// in which ranks answer.
#pragma once

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace chute::core {

// Thrown by a collective on a rank that waited for a rank which failed in the middle of
// the engine's work (that rank called Comm::fail). The message is the failing rank's: "rank
// R of P failed at step S: reason". The communicator is broken from then on.
class PeerFailed : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// What this rank has moved through the communicator (benchmarks, the README's halo
// figures and the run log; not part of any state). Bytes sent to other ranks only: a
// rank's buffer to itself is not a message.
struct CommCounters {
  std::uint64_t exchange_bytes = 0;  // halo updates, ghosts and migrants (both exchanges)
  std::uint64_t exchanges = 0;       // calls of exchange() and exchange_peers()
  // Point-to-point messages this rank sent in exchanges: one per peer in exchange_peers()
  // (empty ones too: they cost a latency), 2 (P - 1) in an all-to-all exchange() (its counts
  // and its bytes), which the engine only falls back to when a migrant must skip a rank.
  std::uint64_t messages = 0;
  std::uint64_t all_to_all = 0;       // calls of exchange()
  std::uint64_t gather_bytes = 0;     // state and energy gathers onto the leader
  std::uint64_t broadcast_bytes = 0;  // the leader's calls (headers, initial states)
  std::uint64_t reductions = 0;       // max and sum of integers
  // Wall-clock time inside the communicator's calls, waiting for peers included.
  std::uint64_t nanoseconds = 0;
};

class Comm {
 public:
  virtual ~Comm() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  // Sends send[r] to every rank r (send.size() == size()); returns what each rank sent here.
  virtual std::vector<std::string> exchange(const std::vector<std::string>& send) = 0;
  // Sends send[i] to rank peers[i] only and leaves in recv[i] what peers[i] sent here: the
  // exchange between neighbouring sub-domains, whose cost does not grow with the rank
  // count. The relation must be symmetric (r lists s exactly when s lists r) and a rank
  // never lists itself. If `sizes_known`, recv[i] already has the size of peers[i]'s
  // message (a ghost update, whose size is fixed between rebuilds) and a message of
  // another size is an error; otherwise recv[i] takes the size sent. recv's strings are
  // reused, so a caller that keeps them between calls allocates nothing in the steady state.
  virtual void exchange_peers(const std::vector<int>& peers, const std::vector<std::string>& send,
                              std::vector<std::string>& recv, bool sizes_known) = 0;
  // exchange_peers(peers, send, recv, true) in halves, so that a rank computes while its
  // messages travel (the ghost update beside the pairs with no ghost): begin posts them,
  // progress lets the transport move them on (large messages need the ranks' calls to
  // advance), finish waits for them. send and recv stay untouched and alive until finish;
  // one such exchange at a time. These defaults exchange at begin, for communicators that
  // cannot overlap.
  virtual void begin_exchange_peers(const std::vector<int>& peers,
                                    const std::vector<std::string>& send,
                                    std::vector<std::string>& recv) {
    exchange_peers(peers, send, recv, true);
  }
  virtual void progress_exchange_peers() {}
  virtual void finish_exchange_peers() {}
  // The maximum of `value` over all ranks.
  virtual std::uint64_t max(std::uint64_t value) = 0;
  // Element-wise sums of `values` (same length on every rank), in place.
  virtual void sum(std::vector<std::uint64_t>& values) = 0;
  // Rank `root`'s bytes, on every rank.
  virtual void broadcast(std::string& bytes, int root) = 0;
  // On `root`: every rank's bytes, by rank; elsewhere: empty.
  virtual std::vector<std::string> gather(const std::string& bytes, int root) = 0;
  // Ends every rank of the job at once with exit code `code` (mpirun's code too).
  [[noreturn]] virtual void abort(const std::string& why, int code) = 0;

  // Called by a rank whose part of a collective computation threw: every other rank's
  // current or next collective throws PeerFailed(why) instead of waiting for this rank
  // forever, so the leader can record the failure before the job is ended. Marks this
  // communicator broken. Never throws.
  virtual void fail(const std::string& why) = 0;
  // After fail() here or a PeerFailed: the ranks are out of step, so every collective
  // throws PeerFailed at once; the only way on is abort().
  virtual bool broken() const = 0;

  const CommCounters& counters() const { return counters_; }

 protected:
  CommCounters counters_;
};

// One rank: exchange and gather return the input, reductions are the identity.
std::shared_ptr<Comm> serial_comm();

// The communicator engines use unless given one: the serial one, or the world of ranks the
// program was started with (cli/main.cpp sets it under mpirun or srun).
std::shared_ptr<Comm> world_comm();
void set_world_comm(std::shared_ptr<Comm> comm);

}  // namespace chute::core
