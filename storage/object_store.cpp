#include "storage/object_store.hpp"

#include <fcntl.h>
#include <sys/stat.h>

#include <algorithm>
#include <stdexcept>

#include "core/sha256.hpp"
#include "storage/atomic_file.hpp"
#include "storage/errors.hpp"
#include "storage/posix_io.hpp"

namespace chute::storage {
namespace {

constexpr unsigned kObjectMode = 0444;  // immutable once published
constexpr std::size_t kFanout = 2;      // hex digits of the address used as directory name

}  // namespace

ObjectStore::ObjectStore(fs::path directory, ZstdOptions options)
    : directory_(std::move(directory)), options_(options) {}

fs::path ObjectStore::path_of(std::string_view address) const {
  if (!core::is_sha256_hex(address)) {
    throw std::invalid_argument("not an object address (64 lowercase hex digits): '" +
                                std::string(address) + "'");
  }
  return directory_ / std::string(address.substr(0, kFanout)) /
         std::string(address.substr(kFanout));
}

bool ObjectStore::contains(std::string_view address) const {
  struct stat st {};
  return ::stat(path_of(address).c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

std::string ObjectStore::put(std::string_view bytes) {
  const std::string address = core::sha256_hex(bytes);
  const fs::path final_path = path_of(address);
  // Present and intact: nothing to do. Present but damaged (a flipped byte, a cut file):
  // these bytes are the object, so writing them again repairs it (atomically, by rename).
  if (contains(address)) {
    try {
      get(address);
      return address;
    } catch (const CorruptDataError&) {
    }
  }

  make_directories_durably(final_path.parent_path());
  // The temporary sits next to its final name so the rename stays within one directory
  // (atomic, no cross-device copy); its ".tmp-" name can never parse as an address.
  TempFile temp(final_path.parent_path());
  zstd_compress_to_fd(bytes, temp.fd(), temp.path(), options_);
  temp.commit(final_path, kObjectMode);
  return address;
}

ByteBuffer ObjectStore::get(std::string_view address, std::string_view kind) const {
  const fs::path file = path_of(address);
  const std::string label = std::string(kind) + " " + file.string();
  UniqueFd fd;
  try {
    fd = open_or_throw(file, O_RDONLY);
  } catch (const NotFoundError&) {
    throw NotFoundError(std::string(kind) + " " + std::string(address) + " not found in " +
                        directory_.string());
  }
  struct stat st {};
  if (::fstat(fd.get(), &st) != 0) throw_errno("cannot stat", file);
  ByteBuffer bytes =
      zstd_decompress_fd(fd.get(), file, static_cast<std::uint64_t>(st.st_size), label);
  const std::string actual = core::sha256_hex(bytes);
  if (actual != address) {
    throw CorruptDataError(label + ": content hash " + actual + " does not match address " +
                           std::string(address));
  }
  return bytes;
}

std::vector<std::string> ObjectStore::list() const {
  std::vector<std::string> addresses;
  std::error_code ec;
  if (!fs::is_directory(directory_, ec)) return addresses;
  for (const auto& fan : fs::directory_iterator(directory_)) {
    if (!fan.is_directory()) continue;
    const std::string prefix = fan.path().filename().string();
    for (const auto& entry : fs::directory_iterator(fan.path())) {
      std::string address = prefix + entry.path().filename().string();
      if (entry.is_regular_file() && core::is_sha256_hex(address)) addresses.push_back(address);
    }
  }
  std::sort(addresses.begin(), addresses.end());
  return addresses;
}

std::size_t ObjectStore::remove_abandoned_temporaries() const {
  std::size_t removed = 0;
  std::error_code ec;
  for (fs::directory_iterator it(directory_, ec), end; !ec && it != end; it.increment(ec))
    if (it->is_directory(ec)) removed += storage::remove_abandoned_temporaries(it->path());
  return removed;
}

}  // namespace chute::storage
