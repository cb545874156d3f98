// Progress line for long work: steps/s, particle-steps/s, ETA and a physical quantity.
// Redraws in place on a terminal; prints a line every ~10 s otherwise (logs, CI).
//
// Rates count only the steps this line has seen done, over the time since it began: a
// line that begins part-way through a phase (a resumed run, or the first report after a
// chunk of steps) does not credit itself with the steps before it, and a stretch too short
// to time (under 50 ms, or no step) shows "-" rather than a rate of millions (issue 28).
// The final line says where the phase got to, which for a stopped run is not its end.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

namespace chute::cli {

class Progress {
 public:
  // `done_steps`: the steps of the phase already done when the line begins.
  Progress(std::string label, std::uint64_t total_steps, std::size_t particles,
           std::uint64_t done_steps = 0);
  // Call as often as convenient; output is rate-limited.
  void update(std::uint64_t done_steps, const std::string& extra);
  // The final line, at `done_steps` (default: the last update's).
  void finish(const std::string& extra);
  void finish(std::uint64_t done_steps, const std::string& extra);

  // steps / seconds, or a negative number where the stretch is too short to time.
  static double rate(std::uint64_t steps, double seconds);

 private:
  void print(std::uint64_t done, const std::string& extra, bool final_line);
  std::string label_;
  std::uint64_t total_;
  std::size_t particles_;
  std::uint64_t first_done_;  // at the start of the line
  std::uint64_t last_done_;
  bool tty_;
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace chute::cli
