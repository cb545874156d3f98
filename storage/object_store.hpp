// Content-addressed, immutable object store: objects/ab/cdef... holds the zstd-compressed
// bytes whose SHA-256 (of the uncompressed bytes) is abcdef....
//
// Objects are published atomically (temporary in the same directory, fsync, rename,
// directory fsync), so an address is either absent or names complete, durable bytes.
// Every read decompresses and re-hashes, so damage is reported rather than returned.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "storage/byte_buffer.hpp"
#include "storage/zstd_stream.hpp"

namespace chute::storage {

class ObjectStore {
 public:
  // directory is the objects folder itself (a run store's root/objects). Nothing is created
  // until the first put, so reading never changes the disk.
  explicit ObjectStore(fs::path directory, ZstdOptions options = {});

  // Stores bytes and returns their address (64 lowercase hex digits). If the address is
  // already present and intact this only hashes and reads it back: objects are immutable,
  // equal address = equal bytes. A present but damaged object is replaced (repaired).
  std::string put(std::string_view bytes);

  // Returns the bytes stored under address after checking that they hash to it. kind names
  // the object in error messages ("checkpoint /store/objects/ab/cd...: zstd frame truncated").
  // Throws NotFoundError if absent, CorruptDataError if damaged; never modifies the store.
  ByteBuffer get(std::string_view address, std::string_view kind = "object") const;

  bool contains(std::string_view address) const;

  // Where address lives (whether or not it exists). Throws std::invalid_argument for a
  // string that is not an address.
  fs::path path_of(std::string_view address) const;

  // Every address present, sorted (temporaries of interrupted writes are skipped).
  std::vector<std::string> list() const;

  // Deletes the temporaries of writes whose process died (storage/atomic_file.hpp); called
  // when a run is opened for writing. Returns how many.
  std::size_t remove_abandoned_temporaries() const;

  const fs::path& directory() const { return directory_; }

 private:
  fs::path directory_;
  ZstdOptions options_;
};

}  // namespace chute::storage
