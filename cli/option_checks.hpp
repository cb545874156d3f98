// Checks of numeric command-line options, with messages that say what was expected. CLI11
// would otherwise take --threads 0, --steps -5 or --until nan as given, wrap a negative
// --burst to 18446744073709551615, or print its range as a 309-digit number.
#pragma once

#include <CLI/CLI.hpp>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <string>
#include <system_error>
#include <thread>

namespace chute::cli {

// A whole number >= min, written as such ("4", not "4.0", "-1" or "1e3").
inline CLI::Validator whole_number_at_least(long long min) {
  const std::string expected = "a whole number >= " + std::to_string(min);
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        long long v = 0;
        const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
        if (r.ec != std::errc() || r.ptr != text.data() + text.size() || v < min)
          return "expected " + expected + ", got \"" + text + "\"";
        return {};
      },
      "INT>=" + std::to_string(min));
}

// A finite number >= min (a size ratio; a flow time or duration with min 0).
inline CLI::Validator finite_number_at_least(double min) {
  char buf[32];
  const std::string bound(buf, std::to_chars(buf, buf + sizeof buf, min).ptr);
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        double v = 0.0;
        const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
        if (r.ec != std::errc() || r.ptr != text.data() + text.size() || !std::isfinite(v) ||
            v < min)
          return "expected a finite number >= " + bound + ", got \"" + text + "\"";
        return {};
      },
      "NUMBER>=" + bound);
}

inline CLI::Validator finite_non_negative() {
  return finite_number_at_least(0.0);
}

// OpenMP threads: 1 up to four per hardware thread (oversubscription is allowed, as the
// determinism tests do, but 10^6 threads would each allocate their buffers and end in
// bad_alloc after gigabytes; issue 28).
inline unsigned max_threads() {
  return 4u * std::max(1u, std::thread::hardware_concurrency());
}
inline CLI::Validator thread_count() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        long long v = 0;
        const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
        const long long most = max_threads();
        if (r.ec != std::errc() || r.ptr != text.data() + text.size() || v < 1 || v > most)
          return "expected a whole number >= 1 and at most " + std::to_string(most) +
                 " (four per hardware thread of this machine), got \"" + text.substr(0, 40) +
                 "\"";
        return {};
      },
      "INT in [1, " + std::to_string(max_threads()) + "]");
}

}  // namespace chute::cli
