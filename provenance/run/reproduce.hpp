// Reproduce-and-verify: re-executes a recorded run from its canonical manifest in a
// scratch store (a ScratchDir, removed afterwards) and compares every digest the original
// recorded (Advanced, Checkpointed, Finished) as the re-execution passes that step,
// stopping at the first difference.
//
// The scratch run keeps the recorded canonical text byte for byte, so it has the original's
// id even when this binary is another build (which is reported, not refused). A fork is
// re-executed from its start checkpoint (the object its first checkpoint names, which an
// exported bundle carries); its parent is a run of its own, reproduced by its own id.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "provenance/manifest/build_info.hpp"
#include "provenance/run/run_driver.hpp"
#include "storage/run_store.hpp"

namespace chute::provenance {

struct ReproduceOptions {
  std::function<void(const ProgressInfo&)> progress;
  std::function<void(const std::string&)> notice;
  std::filesystem::path scratch_parent;  // where the scratch store goes; default: $TMPDIR
  // Verify only up to this flow time (`chute reproduce --until T`): the re-execution stops
  // there and the report counts the recorded steps it reached; the rest is not compared.
  std::optional<double> until_flow_time;
};

struct DigestMismatch {
  std::uint64_t step = 0;
  std::string recorded;
  std::string reproduced;
};

struct ReproduceReport {
  std::string run_id;
  std::size_t recorded_steps = 0;          // K: distinct steps with a recorded digest
  // With --until: the recorded steps at or before the step the re-execution stopped at
  // (the K that "identical" then refers to), and that step.
  std::optional<std::size_t> recorded_until;
  std::uint64_t reached_step = 0;
  std::size_t compared_steps = 0;          // how many of them the re-execution reached and compared
  std::optional<DigestMismatch> mismatch;  // the first step whose digests differ
  // Steps where the original itself recorded more than one digest (a reproducibility
  // failure of the original; the first one recorded is compared).
  std::vector<std::uint64_t> conflicting_steps;
  std::optional<std::string> code_difference;  // set when the recorded build is not this one
  // For a finished run whose log records its profiles' SHA-256: the reproduction's finished
  // file, when its hash differs (the recorded and the reproduced SHA-256).
  std::optional<DigestMismatch> profiles_mismatch;
  bool identical() const {
    return !mismatch && !profiles_mismatch &&
           compared_steps == recorded_until.value_or(recorded_steps) && conflicting_steps.empty();
  }
};

// The fields in which two builds differ, as one sentence; nullopt if they are the same.
std::optional<std::string> code_difference(const BuildInfo& recorded, const BuildInfo& current);

// Reproduces run `run_id` of `store` (which is only read). Throws if the run has no
// recorded digest yet, or a fork's start checkpoint is missing.
ReproduceReport reproduce_run(const storage::RunStore& store, const std::string& run_id,
                              const ReproduceOptions& options = {});

// Reproduces a published record: a folder holding a run's events.log (and its
// manifest.toml, checked against the log when present), such as a campaign's published
// point. Its digests are compared as for a run in a store; a fork or a data-file start
// needs its start state, which only a bundle or a store carries (NotFoundError).
ReproduceReport reproduce_record(const std::filesystem::path& folder,
                                 const ReproduceOptions& options = {});

// Imports a bundle into a scratch store (verifying it, provenance/run/bundle.hpp) and
// reproduces the run it holds; the user's store is not involved.
ReproduceReport reproduce_bundle(const std::filesystem::path& bundle,
                                 const ReproduceOptions& options = {});

}  // namespace chute::provenance
