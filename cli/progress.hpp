// Progress line for long work: steps/s, particle-steps/s, ETA and a physical quantity.
// Redraws in place on a terminal; prints a line every ~10 s otherwise (logs, CI).
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

namespace chute::cli {

class Progress {
 public:
  Progress(std::string label, std::uint64_t total_steps, std::size_t particles);
  // Call as often as convenient; output is rate-limited.
  void update(std::uint64_t done_steps, const std::string& extra);
  void finish(const std::string& extra);

 private:
  void print(std::uint64_t done, const std::string& extra, bool final_line);
  std::string label_;
  std::uint64_t total_;
  std::size_t particles_;
  bool tty_;
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace chute::cli
