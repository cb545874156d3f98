#include "cli/run_checkpoint.hpp"

#include <stdexcept>

#include "provenance/run/run_reference.hpp"
#include "storage/checkpoint.hpp"

namespace chute::cli {

RunCheckpoint read_run_checkpoint(const storage::RunStore& store, const std::string& target) {
  const provenance::RunReference reference = provenance::parse_run_reference(target);
  RunCheckpoint out;
  out.run_id = store.resolve_run(reference.run);
  const storage::RunStatus status = store.status(out.run_id);
  if (reference.step) {
    out.ref = provenance::checkpoint_at_step(status, *reference.step);
  } else if (status.latest_checkpoint) {
    out.ref = *status.latest_checkpoint;
  } else {
    throw std::runtime_error("run " + out.run_id + " has no checkpoint yet");
  }
  out.state =
      storage::read_verified_checkpoint(store.objects(), out.ref.address, out.ref.digest).state;
  return out;
}

}  // namespace chute::cli
