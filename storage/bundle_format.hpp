// The bundle file: a run's records packed into one self-checking file (`chute export`).
//
// Layout (integers little-endian):
//   magic "CHUTEBUNDLE\n" (12 bytes) | u32 format version (1)
//   entries, each: u32 name length | name | u64 content length | u32 CRC32C of name and
//                  content | content
//   end: u32 0xffffffff | 32 bytes SHA-256 of every byte before these 32
// Names are relative paths (no "..", no leading "/", no empty or hidden components). The
// trailing SHA-256 covers the whole file, so any changed byte is caught before anything
// is unpacked; the per-entry CRC names the damaged entry when the hash alone would not.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>

#include "core/sha256.hpp"
#include "storage/atomic_file.hpp"

namespace chute::storage {

// Streams entries into a temporary next to the destination; commit() publishes it
// atomically, so an interrupted export never leaves a partial bundle under its name.
class BundleWriter {
 public:
  explicit BundleWriter(const fs::path& destination);
  void add(std::string_view name, std::string_view content);
  void commit();  // writes the end record and renames into place

 private:
  void write(const void* data, std::size_t size);
  fs::path destination_;
  TempFile temp_;
  core::Sha256 hash_;
};

// True for a name add() accepts.
bool is_valid_bundle_name(std::string_view name);

// Checks the whole file (structure, every CRC, the final SHA-256), then calls `entry` for
// each entry in file order. CorruptDataError naming the file and the problem (and the
// entry, where there is one) for any damage; nothing is passed on before the file passed.
void read_bundle(const fs::path& file,
                 const std::function<void(const std::string& name, std::string content)>& entry);

}  // namespace chute::storage
