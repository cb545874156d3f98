// The step a run's flow began at (flow time 0), read in one place. A run records it in a
// FlowStarted event before its first checkpoint, and every checkpoint carries it too
// (storage::Checkpoint::flow_start_step); a resumed run checks the two agree.
//
// Logs written before FlowStarted existed lack the record; for them the reading rule is:
//   - a run that is not a fork checkpointed its flow start before anything else (every
//     version did), so its lowest checkpointed step is the flow start;
//   - a fork starts from its parent's checkpoint, which carries the flow start; if that
//     object is not in this store, the parent run's flow start (read by the same rule) is.
#pragma once

#include <cstdint>
#include <optional>

#include "storage/run_store.hpp"

namespace chute::storage {

// nullopt while a run has not begun to flow (still settling), or for an old fork whose
// parent checkpoint and parent run are both absent from `store`.
std::optional<std::uint64_t> recorded_flow_start(const RunStore& store, const RunStatus& status);

}  // namespace chute::storage
