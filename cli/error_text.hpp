// One error line a person can read: a message that quotes a huge value (a 50 MB string in
// a manifest, a path of 10^5 characters) keeps its head, which names the file and the key,
// and its tail, which says what was expected, and drops the middle (issue 28).
#pragma once

#include <string>

namespace chute::cli {

inline constexpr std::size_t kErrorTextMax = 2000;

inline std::string error_text(const std::string& message) {
  if (message.size() <= kErrorTextMax) return message;
  const std::size_t keep = kErrorTextMax / 2 - 100;
  return message.substr(0, keep) + " ... [" + std::to_string(message.size() - 2 * keep) +
         " characters not shown] ... " + message.substr(message.size() - keep);
}

}  // namespace chute::cli
