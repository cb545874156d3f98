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
#include <string>
#include <vector>

namespace chute::core {

class Comm {
 public:
  virtual ~Comm() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  // Sends send[r] to every rank r (send.size() == size()); returns what each rank sent here.
  virtual std::vector<std::string> exchange(const std::vector<std::string>& send) = 0;
  // The maximum of `value` over all ranks.
  virtual std::uint64_t max(std::uint64_t value) = 0;
  // Element-wise sums of `values` (same length on every rank), in place.
  virtual void sum(std::vector<std::uint64_t>& values) = 0;
  // Rank `root`'s bytes, on every rank.
  virtual void broadcast(std::string& bytes, int root) = 0;
  // On `root`: every rank's bytes, by rank; elsewhere: empty.
  virtual std::vector<std::string> gather(const std::string& bytes, int root) = 0;
  // Ends every rank of the job at once (a failure that leaves peers inside a collective).
  [[noreturn]] virtual void abort(const std::string& why) = 0;
};

// One rank: exchange and gather return the input, reductions are the identity.
std::shared_ptr<Comm> serial_comm();

// The communicator engines use unless given one: the serial one, or the world of ranks the
// program was started with (cli/main.cpp sets it under mpirun or srun).
std::shared_ptr<Comm> world_comm();
void set_world_comm(std::shared_ptr<Comm> comm);

}  // namespace chute::core
