// The folder `chute report` writes: pages and copied figures, each file written only when
// its bytes change (so a second report of an unchanged store writes nothing, and a browser
// or rsync sees only what moved), through a temporary and a rename (a reader never sees a
// half-written page; not fsynced: the report can always be written again). Also the HTML text rules every page follows: everything from the
// store is escaped, and data for the page's script is JSON inside a non-executable
// <script type="application/json"> element (cli/json_text.hpp escapes "<" there).
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>

namespace chute::cli::report {

// Text for HTML element content and attribute values: & < > " ' escaped.
std::string escape(std::string_view text);

// A whole page: the shared style and script (assets/), a navigation bar, `body`. `root` is
// the relative path from the page to the site's top ("" or "../").
std::string page(const std::string& title, const std::string& root, const std::string& body);

// A temporary beside `target`, then a rename: a reader sees the old file or the new one.
// Not fsynced: the report is derived from the store and is simply written again after a
// crash, and a thousand fsyncs would make a first report of a large store wait on the disk.
void replace_file(const std::filesystem::path& target, const std::string& bytes);

class Site {
 public:
  explicit Site(std::filesystem::path root);
  const std::filesystem::path& root() const { return root_; }

  // Writes `text` to root/relative unless the file already holds exactly these bytes.
  void write(const std::string& relative, const std::string& text);
  // Copies `source` to root/relative unless a file of the same size and modification time
  // is there (the copy takes the source's time).
  void copy(const std::filesystem::path& source, const std::string& relative);
  // Whether root/relative exists (a link's target, checked before it is written).
  bool exists(const std::string& relative) const;

  std::size_t written() const { return written_; }
  std::size_t unchanged() const { return unchanged_; }
  // A page known to be up to date without building it (its inputs did not change).
  void skip() { ++skipped_; }
  std::size_t skipped() const { return skipped_; }

 private:
  std::filesystem::path root_;
  std::size_t written_ = 0, unchanged_ = 0, skipped_ = 0;
};

}  // namespace chute::cli::report
