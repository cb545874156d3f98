#include "storage/profiles_integrity.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <vector>

#include "core/sha256.hpp"
#include "storage/errors.hpp"
#include "storage/posix_io.hpp"

namespace chute::storage {

std::string file_sha256(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw NotFoundError(path.string() + ": no such file");
  UniqueFd fd = open_or_throw(path, O_RDONLY);
  core::Sha256 hash;
  std::vector<char> buffer(1 << 20);
  for (;;) {
    const ssize_t n = ::read(fd.get(), buffer.data(), buffer.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      throw StorageError(path.string() + ": read failed: " + std::strerror(errno));
    }
    if (n == 0) break;
    hash.update(buffer.data(), static_cast<std::size_t>(n));
  }
  return hash.finish_hex();
}

void verify_file_sha256(const std::filesystem::path& path, const std::string& expected,
                        const std::string& recorded_by) {
  if (expected.empty()) return;
  std::string actual;
  try {
    actual = file_sha256(path);
  } catch (const NotFoundError&) {
    throw CorruptDataError(path.string() + ": missing, but " + recorded_by +
                           " records it with SHA-256 " + expected);
  }
  if (actual != expected)
    throw CorruptDataError(path.string() + ": damaged or altered: its SHA-256 is " + actual +
                           " but " + recorded_by + " records " + expected);
}

void verify_run_profiles(const std::filesystem::path& path, const RunStatus& status) {
  verify_file_sha256(path, status.profiles_sha256, "the event log of run " + status.run_id);
}

ProfilesData read_verified_profiles(const RunStore& store, const std::string& run_id,
                                    const ReadOptions& options) {
  const auto path = store.profiles_path(run_id);
  verify_run_profiles(path, store.status(run_id));
  return read_profiles(path, options);
}

}  // namespace chute::storage
