// RUN or RUN@STEP on the command line: a run of the store and one of its checkpoints (the
// latest without @STEP), read and checked against the digest its event log recorded.
#pragma once

#include <string>

#include "core/state.hpp"
#include "storage/run_store.hpp"

namespace chute::cli {

struct RunCheckpoint {
  std::string run_id;
  storage::CheckpointRef ref;
  core::State state;
};

// Throws std::runtime_error naming the run and, for a step without a checkpoint, the steps
// that have one; a damaged object or a digest that differs from the log's is an error too.
RunCheckpoint read_run_checkpoint(const storage::RunStore& store, const std::string& target);

}  // namespace chute::cli
