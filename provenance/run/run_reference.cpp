#include "provenance/run/run_reference.hpp"

#include <charconv>
#include <stdexcept>

namespace chute::provenance {

RunReference parse_run_reference(const std::string& text, bool step_required) {
  const std::string expected = step_required
                                   ? "expected RUN@STEP (a run id or prefix, '@', a checkpoint step)"
                                   : "expected RUN or RUN@STEP (a run id or prefix, then "
                                     "optionally '@' and a checkpoint step)";
  const auto at = text.rfind('@');
  RunReference r;
  r.run = text.substr(0, at);
  if (r.run.empty()) throw std::invalid_argument("'" + text + "': no run; " + expected);
  if (at == std::string::npos) {
    if (step_required) throw std::invalid_argument("'" + text + "': no step; " + expected);
    return r;
  }
  // Whole digits only: std::stoull would say just "stoull" for "@abc", and read "@12x" as
  // 12 and "@-1" as 2^64 - 1.
  const std::string step_text = text.substr(at + 1);
  std::uint64_t step = 0;
  const auto [end, ec] = std::from_chars(step_text.data(), step_text.data() + step_text.size(), step);
  if (step_text.empty() || ec != std::errc() || end != step_text.data() + step_text.size())
    throw std::invalid_argument("'" + text + "': step '" + step_text +
                                "' is not a whole number of steps; " + expected);
  r.step = step;
  return r;
}

storage::CheckpointRef checkpoint_at_step(const storage::RunStatus& status, std::uint64_t step) {
  std::optional<storage::CheckpointRef> found;
  for (const auto& c : status.checkpoints)
    if (c.step == step) found = c;  // the later record wins, as in the fold
  if (found) return *found;
  std::string steps;
  for (const auto& c : status.checkpoints) steps += (steps.empty() ? "" : ", ") + std::to_string(c.step);
  throw std::runtime_error("run " + status.run_id + " has no checkpoint at step " +
                           std::to_string(step) + " (its checkpoints: " +
                           (steps.empty() ? "none" : steps) + ")");
}

}  // namespace chute::provenance
