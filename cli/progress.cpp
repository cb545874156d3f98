#include "cli/progress.hpp"

#include <unistd.h>

#include <cstdio>

namespace chute::cli {

namespace {

constexpr double kShortest = 0.05;  // seconds: below this a rate is noise

}  // namespace

Progress::Progress(std::string label, std::uint64_t total_steps, std::size_t particles,
                   std::uint64_t done_steps, std::chrono::steady_clock::time_point began)
    : label_(std::move(label)),
      total_(total_steps),
      particles_(particles),
      first_done_(done_steps),
      last_done_(done_steps),
      tty_(isatty(STDERR_FILENO) != 0),
      start_(began),
      last_(began) {}

double Progress::rate(std::uint64_t steps, double seconds) {
  return steps > 0 && seconds >= kShortest ? static_cast<double>(steps) / seconds : -1.0;
}

void Progress::update(std::uint64_t done, const std::string& extra) {
  last_done_ = done;
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_).count();
  if (since < (tty_ ? 0.25 : 10.0)) return;
  last_ = now;
  print(done, extra, false);
}

void Progress::finish(const std::string& extra) {
  print(last_done_, extra, true);
}

void Progress::finish(std::uint64_t done, const std::string& extra) {
  last_done_ = done;
  print(done, extra, true);
}

void Progress::print(std::uint64_t done, const std::string& extra, bool final_line) {
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double r = rate(done > first_done_ ? done - first_done_ : 0, elapsed);
  char rates[96] = "-  steps/s  -  M particle-steps/s";
  if (r >= 0.0)
    std::snprintf(rates, sizeof rates, "%.0f steps/s  %.2f M particle-steps/s", r,
                  r * static_cast<double>(particles_) * 1e-6);
  const std::string eta =
      final_line ? std::to_string(static_cast<long long>(elapsed)) + " s"
      : r > 0.0  ? std::to_string(static_cast<long long>(static_cast<double>(total_ - done) / r)) + " s"
                 : "-";
  const double pct = total_ ? 100.0 * static_cast<double>(done) / static_cast<double>(total_) : 100;
  std::fprintf(stderr, "%s%s %5.1f%%  step %llu/%llu  %s  %s %s%s%s", tty_ ? "\r\033[K" : "",
               label_.c_str(), pct, static_cast<unsigned long long>(done),
               static_cast<unsigned long long>(total_), rates, final_line ? "elapsed" : "ETA",
               eta.c_str(), extra.empty() ? "" : ("  " + extra).c_str(),
               (final_line || !tty_) ? "\n" : "");
  std::fflush(stderr);
}

}  // namespace chute::cli
