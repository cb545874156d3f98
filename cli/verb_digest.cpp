// chute digest RUN[@STEP]: the state digest at a checkpointed step (default: the latest),
// recomputed from the checkpoint object and checked against the event log. --json: one
// object with the run id, step, digest and checkpoint object.
#include <cstdio>

#include "cli/json_text.hpp"
#include "cli/run_checkpoint.hpp"
#include "cli/store_option.hpp"
#include "cli/verbs.hpp"

namespace chute::cli {

namespace {

struct DigestOptions {
  std::string target;
  std::optional<std::string> store;
  bool json = false;
};

int digest(const DigestOptions& o) {
  const storage::RunStore store = open_store(o.store);
  const RunCheckpoint c = read_run_checkpoint(store, o.target);
  if (o.json) {
    std::printf("%s\n", JsonObject()
                            .text("run_id", c.run_id)
                            .count("step", c.ref.step)
                            .text("digest", c.ref.digest)
                            .text("object", c.ref.address)
                            .str()
                            .c_str());
    return 0;
  }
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
  cmd->add_flag("--json", o->json, "One JSON object: run_id, step, digest, object");
  cmd->callback([o] { set_exit_code(digest(*o)); });
}

}  // namespace chute::cli
