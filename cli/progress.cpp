#include "cli/progress.hpp"

#include <unistd.h>

#include <cstdio>

namespace chute::cli {

Progress::Progress(std::string label, std::uint64_t total_steps, std::size_t particles)
    : label_(std::move(label)),
      total_(total_steps),
      particles_(particles),
      tty_(isatty(STDERR_FILENO) != 0),
      start_(std::chrono::steady_clock::now()),
      last_(start_) {}

void Progress::update(std::uint64_t done, const std::string& extra) {
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_).count();
  if (since < (tty_ ? 0.25 : 10.0)) return;
  last_ = now;
  print(done, extra, false);
}

void Progress::finish(const std::string& extra) {
  print(total_, extra, true);
}

void Progress::print(std::uint64_t done, const std::string& extra, bool final_line) {
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double rate = elapsed > 0 ? static_cast<double>(done) / elapsed : 0.0;
  const double eta = rate > 0 ? static_cast<double>(total_ - done) / rate : 0.0;
  const double pct = total_ ? 100.0 * static_cast<double>(done) / static_cast<double>(total_) : 100;
  std::fprintf(stderr,
               "%s%s %5.1f%%  step %llu/%llu  %.0f steps/s  %.2f M particle-steps/s  %s %s%s%s",
               tty_ ? "\r\033[K" : "", label_.c_str(), pct, static_cast<unsigned long long>(done),
               static_cast<unsigned long long>(total_), rate,
               rate * static_cast<double>(particles_) * 1e-6, final_line ? "elapsed" : "ETA",
               (std::to_string(static_cast<long long>(final_line ? elapsed : eta)) + " s").c_str(),
               extra.empty() ? "" : ("  " + extra).c_str(), (final_line || !tty_) ? "\n" : "");
  std::fflush(stderr);
}

}  // namespace chute::cli
