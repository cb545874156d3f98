#include "cli/run_checkpoint.hpp"

#include <charconv>
#include <optional>
#include <stdexcept>

#include "core/digest.hpp"
#include "storage/checkpoint.hpp"

namespace chute::cli {

RunCheckpoint read_run_checkpoint(const storage::RunStore& store, const std::string& target) {
  const auto at = target.find('@');
  RunCheckpoint out;
  out.run_id = store.resolve_run(target.substr(0, at));
  const storage::RunStatus status = store.status(out.run_id);
  std::optional<storage::CheckpointRef> ref = status.latest_checkpoint;
  if (at != std::string::npos) {
    // Whole digits only: std::stoull would say just "stoull" for "@abc", and read "@12x"
    // as 12 and "@-1" as 2^64 - 1.
    const std::string text = target.substr(at + 1);
    std::uint64_t step = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), step);
    if (text.empty() || ec != std::errc() || end != text.data() + text.size())
      throw std::runtime_error("'" + text + "' after '@' in '" + target +
                               "' is not a step number (RUN@STEP, STEP in whole steps)");
    ref.reset();
    for (const auto& c : status.checkpoints)
      if (c.step == step) ref = c;
    if (!ref) {
      std::string message = "run " + out.run_id + " has no checkpoint at step " +
                            std::to_string(step) + "; checkpointed steps:";
      for (const auto& c : status.checkpoints) {
        message += ' ';
        message += std::to_string(c.step);
      }
      if (status.checkpoints.empty()) message += " none";
      throw std::runtime_error(message);
    }
  }
  if (!ref) throw std::runtime_error("run " + out.run_id + " has no checkpoint yet");
  out.ref = *ref;
  out.state = storage::read_checkpoint(store.objects(), ref->address);
  const std::string d = core::to_hex(core::state_digest(out.state));
  if (d != ref->digest)
    throw std::runtime_error("checkpoint " + ref->address + " has digest " + d +
                             " but the event log recorded " + ref->digest);
  return out;
}

}  // namespace chute::cli
