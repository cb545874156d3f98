#include "core/comm.hpp"

#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace chute::core {

namespace {

class SerialComm final : public Comm {
 public:
  int rank() const override { return 0; }
  int size() const override { return 1; }
  std::vector<std::string> exchange(const std::vector<std::string>& send) override {
    if (send.size() != 1) throw std::logic_error("serial exchange needs exactly one buffer");
    return send;
  }
  void exchange_peers(const std::vector<int>& peers, const std::vector<std::string>&,
                      std::vector<std::string>& recv, bool) override {
    if (!peers.empty()) throw std::logic_error("a single rank has no peers");
    recv.clear();
  }
  std::uint64_t max(std::uint64_t value) override { return value; }
  void sum(std::vector<std::uint64_t>&) override {}
  void broadcast(std::string&, int) override {}
  std::vector<std::string> gather(const std::string& bytes, int) override { return {bytes}; }
  [[noreturn]] void abort(const std::string& why, int code) override {
    std::fprintf(stderr, "chute: fatal: %s\n", why.c_str());
    std::fflush(stderr);
    std::_Exit(code);
  }
  // one rank: nobody waits for it, so a failure is an ordinary exception
  void fail(const std::string&) override {}
  bool broken() const override { return false; }
};

std::shared_ptr<Comm>& world_slot() {
  static std::shared_ptr<Comm> world = serial_comm();
  return world;
}

}  // namespace

std::shared_ptr<Comm> serial_comm() {
  return std::make_shared<SerialComm>();
}

std::shared_ptr<Comm> world_comm() {
  return world_slot();
}

void set_world_comm(std::shared_ptr<Comm> comm) {
  world_slot() = comm ? std::move(comm) : serial_comm();
}

}  // namespace chute::core
