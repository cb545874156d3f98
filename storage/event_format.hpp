// One-line, human-readable rendering of events, for `chute log`.
#pragma once

#include <cstdint>
#include <string>

#include "storage/events.hpp"

namespace chute::storage {

// "2024-05-01T12:00:00.123Z" (UTC, milliseconds).
std::string format_utc(std::int64_t unix_ns);

// e.g. "#3  2024-05-01T12:00:00.123Z  advanced  steps 0 -> 20000  digest 3fa1..."
// Digests and addresses are printed in full (users copy them); free text is escaped so the
// event stays on one line; the manifest is summarised by its size.
std::string format_event(const Event& event);

}  // namespace chute::storage
