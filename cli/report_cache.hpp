// What `chute report` remembers of each run between reports (DIR/.cache/<id>), so that a
// run whose event log has not grown is neither re-read nor re-drawn: its listing row and
// manifest keys, under a key made of everything its page shows that can change (the log's
// size, its figures' sizes and times, its children, the store's name). The log is
// append-only, so an unchanged size is an unchanged run.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "cli/report_model.hpp"

namespace chute::cli::report {

// The entry stored under `key` at `file`, without events; nullopt if there is none, it was
// stored under another key, or it cannot be read (then the run is simply read again).
std::optional<RunEntry> load_cached(const std::filesystem::path& file, const std::string& key);

// Stores `e` (its summary, manifest and keys) under `key` (report::replace_file).
void save_cached(const std::filesystem::path& file, const std::string& key, const RunEntry& e);

}  // namespace chute::cli::report
