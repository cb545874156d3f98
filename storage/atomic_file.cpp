#include "storage/atomic_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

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

}  // namespace chute::storage
