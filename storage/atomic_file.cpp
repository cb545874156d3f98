#include "storage/atomic_file.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <string>

namespace chute::storage {

TempFile::TempFile(const fs::path& dir) {
  std::string pattern = (dir / (std::string(kPrefix) + "XXXXXX")).string();
  // mkstemp picks a fresh name with O_EXCL, so concurrent writers never share a temporary.
  const int fd = ::mkostemp(pattern.data(), O_CLOEXEC);
  if (fd < 0) throw_errno("cannot create a temporary file in", dir);
  fd_ = UniqueFd(fd);
  path_ = pattern;
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) throw_errno("cannot lock temporary", path_);
}

TempFile::~TempFile() {
  if (!committed_) {
    fd_.reset();
    ::unlink(path_.c_str());
  }
}

void TempFile::commit(const fs::path& final_path, unsigned mode) {
  if (::fchmod(fd_.get(), static_cast<mode_t>(mode)) != 0) throw_errno("cannot chmod", path_);
  fsync_or_throw(fd_.get(), path_);
  fd_.close_or_throw(path_);
  if (::rename(path_.c_str(), final_path.c_str()) != 0) throw_errno("cannot rename to", final_path);
  committed_ = true;
  fs::path dir = final_path.parent_path();
  fsync_directory(dir.empty() ? fs::path(".") : dir);
}

bool is_temp_name(std::string_view file_name) {
  return file_name.starts_with(TempFile::kPrefix);
}

std::size_t remove_abandoned_temporaries(const fs::path& dir, double min_age_s) {
  std::size_t removed = 0;
  std::error_code ec;
  const auto now = fs::file_time_type::clock::now();
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const fs::path path = it->path();
    if (!is_temp_name(path.filename().string()) || !it->is_regular_file(ec)) continue;
    const auto modified = fs::last_write_time(path, ec);
    if (ec || std::chrono::duration<double>(now - modified).count() < min_age_s) continue;
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) continue;
    UniqueFd held(fd);
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) continue;  // its writer is alive
    if (::unlink(path.c_str()) == 0) ++removed;
  }
  return removed;
}

}  // namespace chute::storage
