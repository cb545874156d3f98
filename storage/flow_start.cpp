#include "storage/flow_start.hpp"

#include <algorithm>

#include "storage/checkpoint.hpp"

namespace chute::storage {

namespace {

// Forks of forks are followed this far, a guard against a cycle in a damaged store.
constexpr int kMaxForkDepth = 64;

std::optional<std::uint64_t> flow_start(const RunStore& store, const RunStatus& s, int depth) {
  if (s.flow_start_step) return s.flow_start_step;
  if (!s.fork) {
    if (s.checkpoints.empty()) return std::nullopt;
    return std::min_element(s.checkpoints.begin(), s.checkpoints.end(),
                            [](const auto& a, const auto& b) { return a.step < b.step; })
        ->step;
  }
  if (store.objects().contains(s.fork->parent_checkpoint))
    return read_checkpoint(store.objects(), s.fork->parent_checkpoint).flow_start_step;
  if (depth >= kMaxForkDepth || !store.has_run(s.fork->parent_run_id)) return std::nullopt;
  return flow_start(store, store.status(s.fork->parent_run_id), depth + 1);
}

}  // namespace

std::optional<std::uint64_t> recorded_flow_start(const RunStore& store, const RunStatus& status) {
  return flow_start(store, status, 0);
}

}  // namespace chute::storage
