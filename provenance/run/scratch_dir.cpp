#include "provenance/run/scratch_dir.hpp"

#include <fcntl.h>
#include <stdlib.h>
#include <sys/file.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace chute::provenance {
namespace fs = std::filesystem;

namespace {

constexpr const char* kOwnerFile = ".owner";

std::string prefix_of(const std::string& purpose) {
  return "chute-" + purpose + "-";
}

}  // namespace

void remove_abandoned_scratch(const std::string& purpose, const fs::path& parent) {
  std::error_code ec;
  if (!fs::is_directory(parent, ec)) return;
  const std::string prefix = prefix_of(purpose);
  for (const auto& entry : fs::directory_iterator(parent, ec)) {
    const std::string name = entry.path().filename().string();
    if (!name.starts_with(prefix) || !entry.is_directory(ec)) continue;
    // A directory without an owner file is one being set up this very moment (its creator
    // makes the file right after mkdtemp) or foreign: leave it.
    const int fd = ::open((entry.path() / kOwnerFile).c_str(), O_RDWR | O_CLOEXEC);
    if (fd < 0) continue;
    storage::UniqueFd owner(fd);
    if (::flock(owner.get(), LOCK_EX | LOCK_NB) == 0) fs::remove_all(entry.path(), ec);
  }
}

ScratchDir::ScratchDir(const std::string& purpose, fs::path parent) {
  if (parent.empty()) parent = fs::temp_directory_path();
  remove_abandoned_scratch(purpose, parent);
  std::string tmpl = (parent / (prefix_of(purpose) + "XXXXXX")).string();
  if (::mkdtemp(tmpl.data()) == nullptr)
    throw std::runtime_error("cannot create a scratch directory in " + parent.string() + ": " +
                             std::strerror(errno));
  path_ = tmpl;
  // Locked before it gets its name, so no other process ever sees an unlocked owner file.
  const fs::path pending = path_ / ".owner-pending";
  owner_ = storage::open_or_throw(pending, O_RDWR | O_CREAT | O_CLOEXEC, 0600);
  if (::flock(owner_.get(), LOCK_EX | LOCK_NB) != 0 ||
      ::rename(pending.c_str(), (path_ / kOwnerFile).c_str()) != 0) {
    const int err = errno;
    remove();
    throw std::runtime_error("cannot lock scratch directory " + tmpl + ": " + std::strerror(err));
  }
}

ScratchDir::~ScratchDir() {
  remove();
}

void ScratchDir::remove() {
  if (path_.empty()) return;
  std::error_code ec;
  fs::remove_all(path_, ec);
  owner_.reset();
  path_.clear();
}

}  // namespace chute::provenance
