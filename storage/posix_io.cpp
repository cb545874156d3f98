#include "storage/posix_io.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "storage/errors.hpp"

namespace chute::storage {

UniqueFd& UniqueFd::operator=(UniqueFd&& other) noexcept {
  if (this != &other) {
    reset();
    fd_ = other.release();
  }
  return *this;
}

int UniqueFd::release() {
  const int fd = fd_;
  fd_ = -1;
  return fd;
}

void UniqueFd::reset() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

void UniqueFd::close_or_throw(const fs::path& file) {
  const int fd = release();
  if (fd >= 0 && ::close(fd) != 0) throw_errno("cannot close", file);
}

void throw_errno(std::string_view what, const fs::path& file) {
  const int err = errno;
  std::string message = std::string(what) + " " + file.string() + ": " + std::strerror(err);
  if (err == ENOENT) throw NotFoundError(message);
  throw StorageError(message);
}

UniqueFd open_or_throw(const fs::path& file, int flags, unsigned mode) {
  int fd;
  do {
    fd = ::open(file.c_str(), flags | O_CLOEXEC, static_cast<mode_t>(mode));
  } while (fd < 0 && errno == EINTR);
  if (fd < 0) throw_errno("cannot open", file);
  return UniqueFd(fd);
}

void write_all(int fd, const void* data, std::size_t size, const fs::path& file) {
  const auto* p = static_cast<const char*>(data);
  while (size > 0) {
    const ssize_t n = ::write(fd, p, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw_errno("cannot write", file);
    }
    p += n;
    size -= static_cast<std::size_t>(n);
  }
}

std::size_t read_up_to(int fd, void* data, std::size_t size, const fs::path& file) {
  auto* p = static_cast<char*>(data);
  std::size_t total = 0;
  while (total < size) {
    const ssize_t n = ::read(fd, p + total, size - total);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw_errno("cannot read", file);
    }
    if (n == 0) break;
    total += static_cast<std::size_t>(n);
  }
  return total;
}

std::string read_whole_file(const fs::path& file) {
  UniqueFd fd = open_or_throw(file, O_RDONLY);
  struct stat st {};
  if (::fstat(fd.get(), &st) != 0) throw_errno("cannot stat", file);
  std::string bytes(static_cast<std::size_t>(st.st_size), '\0');
  bytes.resize(read_up_to(fd.get(), bytes.data(), bytes.size(), file));
  // The file may have grown since fstat (an event log being appended to): read the rest.
  char chunk[65536];
  for (std::size_t n; (n = read_up_to(fd.get(), chunk, sizeof chunk, file)) > 0;) {
    bytes.append(chunk, n);
  }
  return bytes;
}

void fsync_or_throw(int fd, const fs::path& file) {
  if (::fsync(fd) != 0) throw_errno("cannot fsync", file);
}

void fdatasync_or_throw(int fd, const fs::path& file) {
  if (::fdatasync(fd) != 0) throw_errno("cannot fdatasync", file);
}

void fsync_directory(const fs::path& dir) {
  UniqueFd fd = open_or_throw(dir, O_RDONLY | O_DIRECTORY);
  fsync_or_throw(fd.get(), dir);
}

void rename_durably(const fs::path& from, const fs::path& to) {
  fs::rename(from, to);
  fsync_directory(to.has_parent_path() ? to.parent_path() : fs::path("."));
}

bool make_directory_durably(const fs::path& dir) {
  if (::mkdir(dir.c_str(), 0755) != 0) {
    if (errno == EEXIST && fs::is_directory(dir)) return false;
    throw_errno("cannot create directory", dir);
  }
  fs::path parent = dir.parent_path();
  fsync_directory(parent.empty() ? fs::path(".") : parent);
  return true;
}

void make_directories_durably(const fs::path& dir) {
  if (dir.empty() || fs::is_directory(dir)) return;
  make_directories_durably(dir.parent_path());
  make_directory_durably(dir);
}

}  // namespace chute::storage
