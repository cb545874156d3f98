// chute digest RUN[@STEP]: the state digest at a checkpointed step (default: the latest),
// recomputed from the checkpoint object and checked against the event log.
#include <charconv>
#include <cstdio>
#include <stdexcept>

#include "cli/store_option.hpp"
#include "cli/verbs.hpp"
#include "core/digest.hpp"
#include "storage/checkpoint.hpp"

namespace chute::cli {

namespace {

struct DigestOptions {
  std::string target;
  std::optional<std::string> store;
};

int digest(const DigestOptions& o) {
  storage::RunStore store = open_store(o.store);
  const auto at = o.target.find('@');
  const std::string id = store.resolve_run(o.target.substr(0, at));
  const storage::RunStatus status = store.status(id);
  std::optional<storage::CheckpointRef> ref = status.latest_checkpoint;
  if (at != std::string::npos) {
    // Whole digits only: std::stoull would say just "stoull" for "@abc", and read "@12x"
    // as 12 and "@-1" as 2^64 - 1.
    const std::string text = o.target.substr(at + 1);
    std::uint64_t step = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), step);
    if (text.empty() || ec != std::errc() || end != text.data() + text.size())
      throw std::runtime_error("'" + text + "' after '@' in '" + o.target +
                               "' is not a step number (RUN@STEP, STEP in whole steps)");
    ref.reset();
    for (const auto& c : status.checkpoints)
      if (c.step == step) ref = c;
    if (!ref) {
      std::string steps;
      for (const auto& c : status.checkpoints) steps += " " + std::to_string(c.step);
      throw std::runtime_error("run " + id + " has no checkpoint at step " + std::to_string(step) +
                               "; checkpointed steps:" + (steps.empty() ? " none" : steps));
    }
  }
  if (!ref) throw std::runtime_error("run " + id + " has no checkpoint yet");
  const core::State state = storage::read_checkpoint(store.objects(), ref->address);
  const std::string d = core::to_hex(core::state_digest(state));
  if (d != ref->digest)
    throw std::runtime_error("checkpoint " + ref->address + " has digest " + d +
                             " but the event log recorded " + ref->digest);
  std::printf("step %llu\ndigest %s\n", static_cast<unsigned long long>(ref->step), d.c_str());
  return 0;
}

}  // namespace

void register_digest(CLI::App& app) {
  auto* cmd = app.add_subcommand("digest", "Print the state digest at a checkpointed step");
  auto o = std::make_shared<DigestOptions>();
  cmd->add_option("run", o->target, "RUN or RUN@STEP")->required();
  add_store_option(cmd, o->store);
  cmd->callback([o] { set_exit_code(digest(*o)); });
}

}  // namespace chute::cli
