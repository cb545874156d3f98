// A private temporary directory that is removed when its owner is done with it, and by
// the next owner if its process died (kill -9 skips destructors).
//
// The directory <parent>/chute-<purpose>-XXXXXX holds a file ".owner" that the creating
// process keeps flock'ed; flock locks die with their process, so a directory whose owner
// file can be locked belongs to nobody and is removed by the next ScratchDir of the same
// purpose.
#pragma once

#include <filesystem>
#include <string>

#include "storage/posix_io.hpp"

namespace chute::provenance {

class ScratchDir {
 public:
  // Under `parent` (default: the system temporary directory, $TMPDIR or /tmp).
  explicit ScratchDir(const std::string& purpose, std::filesystem::path parent = {});
  ~ScratchDir();
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;

  const std::filesystem::path& path() const { return path_; }
  // Removes the directory now (also done by the destructor).
  void remove();

 private:
  std::filesystem::path path_;
  storage::UniqueFd owner_;
};

// Removes the abandoned chute-<purpose>-* directories under `parent` (see above).
void remove_abandoned_scratch(const std::string& purpose, const std::filesystem::path& parent);

}  // namespace chute::provenance
