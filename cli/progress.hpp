// Progress line for long work: steps/s, particle-steps/s, ETA and a physical quantity.
// Redraws in place on a terminal; prints a line every ~10 s otherwise (logs, CI).
//
// Rates count the steps done since the line began, over the time since then: the caller
// says when that was and how far the phase had got (the terminal's driver options take the
// moment of the previous message, just before the phase's first chunk of steps, and steps
// from the phase's start), and a stretch too short to time (under 50 ms, or no step)
// shows "-" rather than a rate of millions (issue 28).
// The final line says where the phase got to, which for a stopped run is not its end.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

namespace chute::cli {

class Progress {
 public:
  // `done_steps`: the steps of the phase already done at `began` (default: now).
  Progress(std::string label, std::uint64_t total_steps, std::size_t particles,
           std::uint64_t done_steps = 0,
           std::chrono::steady_clock::time_point began = std::chrono::steady_clock::now());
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
