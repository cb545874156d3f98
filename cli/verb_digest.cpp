// chute digest RUN[@STEP]: the state digest at a checkpointed step (default: the latest),
// recomputed from the checkpoint object and checked against the event log.
#include <cstdio>

#include "cli/run_checkpoint.hpp"
#include "cli/store_option.hpp"
#include "cli/verbs.hpp"

namespace chute::cli {

namespace {

struct DigestOptions {
  std::string target;
  std::optional<std::string> store;
};

int digest(const DigestOptions& o) {
  const storage::RunStore store = open_store(o.store);
  const RunCheckpoint c = read_run_checkpoint(store, o.target);
  std::printf("step %llu\ndigest %s\n", static_cast<unsigned long long>(c.ref.step),
              c.ref.digest.c_str());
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
