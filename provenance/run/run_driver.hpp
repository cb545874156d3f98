// Executes a run recorded in the store: builds or restores the state, steps it, and records
// what happened (events, checkpoints, profiles). The CLI verbs run/resume are thin wrappers.
//
// Crash safety: a checkpoint object is durable before the event that names it is appended;
// profile samples written after the latest checkpoint are dropped on resume and recomputed,
// so a run killed at any moment and resumed ends with the same bits and the same files as
// one that never stopped.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "provenance/manifest/canonical.hpp"  // recorded_manifest, which its callers use beside it
#include "provenance/manifest/manifest.hpp"
#include "storage/run_store.hpp"

namespace chute::provenance {

struct ProgressInfo {
  const char* phase;  // "settling" or "flowing"
  std::uint64_t step;
  std::uint64_t phase_start;
  std::uint64_t phase_end;
  std::size_t particles;
  double kinetic_energy;
};

struct DriverOptions {
  // Stop (unfinished, resumable) once the flow time reaches this; default: the duration.
  std::optional<double> until_flow_time;
  // Stop after this many flowing steps from the start of this invocation.
  std::optional<std::uint64_t> max_flow_steps;
  std::function<void(const ProgressInfo&)> progress;
  std::function<void(const std::string&)> notice;  // one-line messages for the user
  // Called with the state digest at every checkpoint the run records (including the
  // settled start and a fork's start) and at every step of `digest_steps` it passes;
  // returning false stops the run there, unfinished and resumable. `chute reproduce`
  // compares each digest with the original's as the run goes.
  std::function<bool(std::uint64_t step, const std::string& digest)> on_digest;
  // Extra flowing steps at which to stop and digest the state without storing it (the
  // steps where an interrupted original recorded a checkpoint off the schedule). Splitting
  // an advance never changes the trajectory.
  std::vector<std::uint64_t> digest_steps;
};

struct RunResult {
  std::string run_id;
  std::uint64_t step = 0;
  std::string digest;
  bool finished = false;
  int stop_signal = 0;  // the signal that stopped it (provenance/run/stop_request.hpp), or 0
};

// Creates the run of `manifest` (refusing if its id already exists) and runs it. A run
// from a LAMMPS data file needs a pinned manifest (provenance/run/lammps_start.hpp) and the
// file's bytes, stored as an object before the run is created; without them, the object
// must already be in the store.
RunResult start_run(storage::RunStore& store, const Manifest& manifest,
                    const DriverOptions& options = {}, const std::string* lammps_data = nullptr);

// Creates a run from a recorded canonical manifest, kept byte for byte (its [code] part
// names the build that made the original, not this binary), and runs it: the scratch run
// of `chute reproduce`. A forked record starts from its parent checkpoint, which must be
// in `store`'s objects.
// `fork_note` goes into the Forked record of a fork (free text, not part of the id).
RunResult start_recorded_run(storage::RunStore& store, const std::string& canonical,
                             const DriverOptions& options = {}, const std::string& fork_note = {});

// Continues a run from its latest checkpoint (or from the start if it has none; a fork
// from its parent checkpoint).
RunResult resume_run(storage::RunStore& store, const std::string& run_id,
                     const DriverOptions& options = {});

}  // namespace chute::provenance
