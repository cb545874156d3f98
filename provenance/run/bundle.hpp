// Exporting a run as a self-contained bundle file and importing it into another store
// (`chute export`, `chute import`). The file format is storage/bundle_format.hpp.
//
// Entries: "manifest" (the canonical text, first), "events.log" (the log's intact
// prefix, byte for byte), "objects/<address>" (each exported checkpoint, as the store
// keeps it: its zstd file), "profiles.h5" and "slices/<name>.h5" when present.
//
// Import checks everything before the store sees any of it: the bundle's own hashes, the
// run id (the SHA-256 of the manifest), that the log is a well-formed run whose RunCreated
// holds that manifest, that every object decompresses to bytes hashing to its address,
// that every checkpoint decodes to a state with the digest the log recorded, and that the
// profile file names the run. It stages the run inside the store root and publishes it by
// renames (objects first, then the run directory in one rename), so a refused or
// interrupted import leaves the store's runs as they were.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>

#include "storage/run_store.hpp"

namespace chute::provenance {

// Which checkpoints a bundle carries. `ends`: the first and the last (what reproduce and
// fork need, and the final state); `all`; `latest`: the last only (plus a fork's start,
// which reproduce needs), the smallest bundle that `chute resume` continues from, which is
// how an unfinished campaign point travels to another machine.
enum class BundleCheckpoints { ends, all, latest };

struct ExportOptions {
  BundleCheckpoints checkpoints = BundleCheckpoints::ends;
  // `chute export` gives up on a stop request (SIGTERM, Ctrl-C) between entries, leaving
  // nothing. A campaign's carry does not: it is written after the runs stopped, very
  // often because of that request, and is then what lets the next machine continue.
  bool stop_on_request = true;
};

struct ExportResult {
  std::size_t checkpoints = 0;
  std::uint64_t bytes = 0;  // size of the bundle file
};

// Writes run `run_id` of `store` to `out` (atomically). Takes the run's writer lock for
// the duration, so a run being executed is refused (RunLockedError) instead of exported
// half-written.
ExportResult export_bundle(const storage::RunStore& store, const std::string& run_id,
                           const std::filesystem::path& out, const ExportOptions& options = {});

struct ImportResult {
  std::string run_id;
  std::size_t objects_added = 0;
  bool already_present = false;  // the run was in the store; only missing objects added
};

// Verifies and adds the bundle's run to `store`. CorruptDataError (or ManifestError) for
// a damaged or inconsistent bundle, with the store left unchanged.
ImportResult import_bundle(storage::RunStore& store, const std::filesystem::path& bundle);

}  // namespace chute::provenance
