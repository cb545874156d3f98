// Publishing a file atomically: write a temporary in the destination's directory, fsync,
// rename over the final name, fsync the directory. Readers see either no file or the
// complete one, even across a crash.
#pragma once

#include <filesystem>
#include <string_view>

#include "storage/posix_io.hpp"

namespace chute::storage {

class TempFile {
 public:
  // Temporary names start with ".tmp-" and end in random letters, so they can never be
  // mistaken for the final names used in this layer (hex addresses, fixed file names).
  static constexpr std::string_view kPrefix = ".tmp-";

  // Creates a new, empty, uniquely named temporary in dir (which must exist), flock'ed
  // while this object lives: a temporary nobody holds was left by a process that died.
  explicit TempFile(const fs::path& dir);
  // Removes the temporary unless commit() succeeded.
  ~TempFile();
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;

  int fd() const { return fd_.get(); }
  const fs::path& path() const { return path_; }

  // fsyncs the contents, sets the permissions, renames to final_path (same directory) and
  // fsyncs the directory. An existing file at final_path is replaced.
  void commit(const fs::path& final_path, unsigned mode);

 private:
  fs::path path_;
  UniqueFd fd_;
  bool committed_ = false;
};

// True if a directory entry's name is one of TempFile's temporaries.
bool is_temp_name(std::string_view file_name);

// Removes the temporaries in dir that a killed writer left: unlocked, and not modified for
// `min_age_s` seconds (a temporary is locked a moment after it is created; the age keeps a
// sweep from taking one in that moment). Returns how many it removed; never throws.
std::size_t remove_abandoned_temporaries(const fs::path& dir, double min_age_s = 60.0);

}  // namespace chute::storage
