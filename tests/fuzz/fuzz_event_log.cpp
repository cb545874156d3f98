// The event-log reader (CRC framing, Cap'n Proto records) and the fold of its events into
// a run status.
#include <cstdint>

#include "fuzz_input.hpp"
#include "storage/errors.hpp"
#include "storage/event_log.hpp"
#include "storage/run_status.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const auto log = chute::storage::parse_event_log(chute::fuzz::text_of(data, size), "fuzz.log");
    chute::storage::fold(log.events);
  } catch (const chute::storage::CorruptDataError&) {
  }
  return 0;
}
