// A run's append-only event log file: a sequence of framed records.
//
// Frame layout (little-endian):
//   u32 payload length | u32 CRC32C of those 4 length bytes | u32 CRC32C of payload | payload
// The payload is one encoded Event (events.hpp). The length has its own CRC so that a
// damaged length is recognised as damage instead of being mistaken for a frame that runs
// past the end of the file (which would look like a torn tail and drop good records).
//
// Recovery rules when a log is read:
//   * torn tail (dropped, with a warning): fewer bytes left than a frame header; a frame
//     whose length runs past end of file; a final frame (ending exactly at end of file)
//     whose payload CRC fails; or a damaged header followed only by zero bytes, which is
//     what a crash leaves when the filesystem had extended the file but not written it.
//   * anything else that fails a check (a bad CRC with more data after it, a record that
//     does not decode, a sequence number out of order) is an error: never skipped.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "storage/events.hpp"
#include "storage/posix_io.hpp"

namespace chute::storage {

inline constexpr std::size_t kFrameHeaderBytes = 12;

// One framed record, ready to append.
std::string frame_record(std::string_view payload);

struct LogContents {
  std::vector<Event> events;
  std::uint64_t valid_bytes = 0;  // length of the intact prefix holding events
  std::uint64_t file_bytes = 0;
  std::string warning;  // non-empty if a torn tail was found (and ignored)
};

// Parses a log image; file only names the log in messages. Throws CorruptDataError for
// damage that is not a torn tail.
LogContents parse_event_log(std::string_view bytes, const fs::path& file);

// Reads a log without changing it (a torn tail is reported, not removed): for `chute log`
// and status queries, which may run while another process appends.
LogContents read_event_log(const fs::path& file);

// The writer's handle: the caller must hold the run's lock (run_store.hpp).
class EventLog {
 public:
  // Opens file for appending, creating it if missing. A torn tail is truncated away (and
  // the truncation synced) and described by recovery_warning().
  static EventLog open(const fs::path& file);
  // Publishes file holding `first` as its only event, atomically (temporary, fsync,
  // rename): a reader finds no log or one that starts with it, never an empty one. Then
  // opens it for appending. The caller holds the file's writer lock; an existing file is
  // replaced only if it holds no event (a creation killed before its first record).
  static EventLog create(const fs::path& file, EventBody first);

  EventLog(EventLog&&) noexcept = default;
  EventLog& operator=(EventLog&&) noexcept = default;

  const fs::path& path() const { return path_; }
  const std::vector<Event>& events() const { return events_; }
  const std::string& recovery_warning() const { return recovery_warning_; }

  // Appends body with the next sequence number and the current wall-clock time, as one
  // write followed by fdatasync; returns the stored event. If the write fails the file is
  // cut back to its previous end and StorageError is thrown.
  const Event& append(EventBody body);

 private:
  EventLog(fs::path path, UniqueFd fd, LogContents contents);

  fs::path path_;
  UniqueFd fd_;
  std::vector<Event> events_;
  std::uint64_t size_ = 0;
  std::string recovery_warning_;
};

}  // namespace chute::storage
