#include "provenance/run/stop_request.hpp"

#include <signal.h>

#include <atomic>

namespace chute::provenance {
namespace {

std::atomic<int> g_stop_signal{0};
static_assert(std::atomic<int>::is_always_lock_free, "a signal handler needs a lock-free flag");

void on_stop_signal(int sig) {
  // A second Ctrl-C means "now": the default action ends the process (a kill, which the
  // store survives; resume continues from the last checkpoint).
  if (sig == SIGINT && g_stop_signal.load() != 0) {
    ::signal(SIGINT, SIG_DFL);
    ::raise(SIGINT);
    return;
  }
  int expected = 0;
  g_stop_signal.compare_exchange_strong(expected, sig);
}

void install(int sig) {
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  // Restart interrupted system calls: a write or fsync in progress must not fail with EINTR
  // just because a stop was requested.
  action.sa_flags = SA_RESTART;
  ::sigaction(sig, &action, nullptr);
}

}  // namespace

void install_stop_handlers() {
  install(SIGTERM);
  install(SIGINT);
}

void ignore_file_size_signal() {
  ::signal(SIGXFSZ, SIG_IGN);
}

int stop_signal() {
  return g_stop_signal.load();
}

std::string signal_name(int signal_number) {
  switch (signal_number) {
    case SIGTERM:
      return "SIGTERM";
    case SIGINT:
      return "SIGINT";
    case SIGHUP:
      return "SIGHUP";
    case SIGUSR1:
      return "SIGUSR1";
  }
  return "signal " + std::to_string(signal_number);
}

}  // namespace chute::provenance
