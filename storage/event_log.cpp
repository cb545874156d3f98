#include "storage/event_log.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>

#include "storage/atomic_file.hpp"
#include "storage/crc32c.hpp"
#include "storage/errors.hpp"

namespace chute::storage {
namespace {

std::uint32_t get_le32(const char* p) {
  const auto* u = reinterpret_cast<const unsigned char*>(p);
  return std::uint32_t{u[0]} | std::uint32_t{u[1]} << 8 | std::uint32_t{u[2]} << 16 |
         std::uint32_t{u[3]} << 24;
}

void put_le32(char* out, std::uint32_t v) {
  for (int b = 0; b < 4; ++b) out[b] = static_cast<char>((v >> (8 * b)) & 0xFFu);
}

bool all_zero(std::string_view bytes) {
  return std::all_of(bytes.begin(), bytes.end(), [](char c) { return c == 0; });
}

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace

std::string frame_record(std::string_view payload) {
  if (payload.size() > 0xFFFFFFFFu) throw std::invalid_argument("event record over 4 GiB");
  std::string frame(kFrameHeaderBytes + payload.size(), '\0');
  put_le32(frame.data(), static_cast<std::uint32_t>(payload.size()));
  put_le32(frame.data() + 4, crc32c(frame.data(), 4));
  put_le32(frame.data() + 8, crc32c(payload));
  std::copy(payload.begin(), payload.end(), frame.begin() + kFrameHeaderBytes);
  return frame;
}

LogContents parse_event_log(std::string_view bytes, const fs::path& file) {
  LogContents out;
  out.file_bytes = bytes.size();
  const std::string name = "event log " + file.string();
  std::size_t offset = 0;
  auto torn = [&](const std::string& why) {
    out.warning = name + ": dropped a torn final record at byte " + std::to_string(offset) + " (" +
                  why + "; " + std::to_string(bytes.size() - offset) + " bytes)";
  };
  while (offset < bytes.size()) {
    const std::string_view rest = bytes.substr(offset);
    if (rest.size() < kFrameHeaderBytes) {
      torn("incomplete frame header");
      break;
    }
    const std::uint32_t length = get_le32(rest.data());
    if (crc32c(rest.data(), 4) != get_le32(rest.data() + 4)) {
      if (all_zero(rest)) {
        torn("zero-filled tail");
        break;
      }
      throw CorruptDataError(name + ": record " + std::to_string(out.events.size()) + " at byte " +
                             std::to_string(offset) +
                             " has a damaged frame header (length CRC mismatch)");
    }
    if (rest.size() - kFrameHeaderBytes < length) {
      torn("frame of " + std::to_string(length) + " payload bytes runs past end of file");
      break;
    }
    const std::string_view payload = rest.substr(kFrameHeaderBytes, length);
    if (crc32c(payload) != get_le32(rest.data() + 8)) {
      if (kFrameHeaderBytes + length == rest.size()) {
        torn("payload CRC mismatch in the final frame");
        break;
      }
      throw CorruptDataError(name + ": record " + std::to_string(out.events.size()) + " at byte " +
                             std::to_string(offset) +
                             " fails its CRC32C check and is followed by more records");
    }
    const std::string source = name + " record " + std::to_string(out.events.size()) + " at byte " +
                               std::to_string(offset);
    Event event = decode_event(payload, source);
    if (event.sequence != out.events.size()) {
      throw CorruptDataError(source + ": sequence number " + std::to_string(event.sequence) +
                             ", expected " + std::to_string(out.events.size()));
    }
    out.events.push_back(std::move(event));
    offset += kFrameHeaderBytes + length;
    out.valid_bytes = offset;
  }
  return out;
}

LogContents read_event_log(const fs::path& file) {
  return parse_event_log(read_whole_file(file), file);
}

EventLog::EventLog(fs::path path, UniqueFd fd, LogContents contents)
    : path_(std::move(path)),
      fd_(std::move(fd)),
      events_(std::move(contents.events)),
      size_(contents.valid_bytes),
      recovery_warning_(std::move(contents.warning)) {}

EventLog EventLog::open(const fs::path& file) {
  const bool existed = fs::exists(file);
  UniqueFd fd = open_or_throw(file, O_RDWR | O_CREAT | O_APPEND, 0644);
  if (!existed) {
    fs::path dir = file.parent_path();
    fsync_directory(dir.empty() ? fs::path(".") : dir);
  }
  LogContents contents = parse_event_log(read_whole_file(file), file);
  if (contents.valid_bytes != contents.file_bytes) {
    if (::ftruncate(fd.get(), static_cast<off_t>(contents.valid_bytes)) != 0) {
      throw_errno("cannot truncate torn tail of", file);
    }
    fsync_or_throw(fd.get(), file);
  }
  return EventLog(file, std::move(fd), std::move(contents));
}

EventLog EventLog::create(const fs::path& file, EventBody first) {
  if (fs::exists(file) && !read_event_log(file).events.empty())
    throw StorageError(file.string() + " already holds events");
  {
    const fs::path dir = file.parent_path().empty() ? fs::path(".") : file.parent_path();
    TempFile temp(dir);
    const std::string frame = frame_record(encode_event(Event{0, now_ns(), std::move(first)}));
    write_all(temp.fd(), frame.data(), frame.size(), temp.path());
    temp.commit(file, 0644);
  }
  return open(file);
}

const Event& EventLog::append(EventBody body) {
  Event event{events_.size(), now_ns(), std::move(body)};
  const std::string frame = frame_record(encode_event(event));
  try {
    write_all(fd_.get(), frame.data(), frame.size(), path_);
    fdatasync_or_throw(fd_.get(), path_);
  } catch (...) {
    // Leave no partial frame behind for the next append to follow (best effort: if this
    // fails too, the next open sees a torn tail and drops it).
    if (::ftruncate(fd_.get(), static_cast<off_t>(size_)) == 0) ::fdatasync(fd_.get());
    throw;
  }
  size_ += frame.size();
  events_.push_back(std::move(event));
  return events_.back();
}

}  // namespace chute::storage
