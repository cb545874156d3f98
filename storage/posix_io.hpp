// Thin, exception-throwing wrappers over the POSIX file calls the storage layer needs
// (durability needs fsync, fdatasync, flock and rename, which std::filesystem lacks).
// Every error message names the file and quotes strerror.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace chute::storage {

namespace fs = std::filesystem;

// Owns a file descriptor; closes it on destruction.
class UniqueFd {
 public:
  UniqueFd() = default;
  explicit UniqueFd(int fd) : fd_(fd) {}
  ~UniqueFd() { reset(); }
  UniqueFd(UniqueFd&& other) noexcept : fd_(other.release()) {}
  UniqueFd& operator=(UniqueFd&& other) noexcept;
  UniqueFd(const UniqueFd&) = delete;
  UniqueFd& operator=(const UniqueFd&) = delete;

  int get() const { return fd_; }
  bool valid() const { return fd_ >= 0; }
  int release();
  void reset();
  // Closes now and reports a failed close (which can be a deferred write error).
  void close_or_throw(const fs::path& file);

 private:
  int fd_ = -1;
};

// Throws StorageError "<what> <file>: <strerror(errno)>"; NotFoundError for ENOENT.
[[noreturn]] void throw_errno(std::string_view what, const fs::path& file);

// open(2) that throws on failure.
UniqueFd open_or_throw(const fs::path& file, int flags, unsigned mode = 0644);

// Writes every byte, continuing after short writes and EINTR.
void write_all(int fd, const void* data, std::size_t size, const fs::path& file);

// Reads up to size bytes (fewer only at end of file); returns the count read.
std::size_t read_up_to(int fd, void* data, std::size_t size, const fs::path& file);

// Reads a whole file into memory.
std::string read_whole_file(const fs::path& file);

void fsync_or_throw(int fd, const fs::path& file);
void fdatasync_or_throw(int fd, const fs::path& file);

// Makes a directory's entries (a created, renamed or removed file) durable.
void fsync_directory(const fs::path& dir);

// The publishing step of every write-aside-then-rename in the store: renames `from` (whose
// contents the caller has made durable) over `to`, then syncs `to`'s directory, so after a
// crash `to` is the old file or the new one, complete.
void rename_durably(const fs::path& from, const fs::path& to);

// Creates dir (not its parents) if it is missing, and makes its creation durable by
// syncing the parent. Returns true if it was created.
bool make_directory_durably(const fs::path& dir);

// make_directory_durably for dir and each missing ancestor.
void make_directories_durably(const fs::path& dir);

}  // namespace chute::storage
