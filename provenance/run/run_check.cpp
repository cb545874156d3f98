#include "provenance/run/run_check.hpp"

#include <algorithm>
#include <exception>
#include <vector>

#include "provenance/manifest/canonical.hpp"
#include "storage/errors.hpp"
#include "storage/profiles_integrity.hpp"

namespace chute::provenance {

void require_genuine(const storage::RunStatus& status, const std::string& id) {
  if (status.run_id != id)
    throw storage::CorruptDataError("runs/" + id + " holds the event log of run " + status.run_id +
                                    " (a renamed or copied folder)");
  const std::string hashed = run_id(status.manifest);
  if (hashed != id)
    throw storage::CorruptDataError("runs/" + id + ": its recorded manifest hashes to " + hashed +
                                    ", not to the run id (the log was altered)");
}

IntactCheckpoint intact_checkpoint(const storage::RunStore& store,
                                         const storage::RunStatus& status,
                                         const std::function<void(const std::string&)>& notice) {
  std::vector<storage::CheckpointRef> refs = status.checkpoints;
  std::stable_sort(refs.begin(), refs.end(),
                   [](const auto& a, const auto& b) { return a.step > b.step; });
  std::exception_ptr first_error;
  for (const auto& ref : refs) {
    try {
      return {ref, storage::read_verified_checkpoint(store.objects(), ref.address, ref.digest)};
    } catch (const storage::CorruptDataError& e) {
      if (!first_error) first_error = std::current_exception();
      if (notice)
        notice("the checkpoint at step " + std::to_string(ref.step) + " cannot be used (" +
               e.what() + "); trying an earlier one");
    } catch (const storage::NotFoundError& e) {
      if (!first_error) first_error = std::current_exception();
      if (notice)
        notice("the checkpoint at step " + std::to_string(ref.step) + " is missing (" + e.what() +
               "); trying an earlier one");
    }
  }
  std::rethrow_exception(first_error);
}

std::optional<std::string> run_damage(const storage::RunStore& store, const std::string& id) {
  try {
    const storage::RunStatus status = store.status(id);
    require_genuine(status, id);
    storage::verify_run_profiles(store.profiles_path(id), status);
    return std::nullopt;
  } catch (const std::exception& e) {
    return std::string(e.what());
  }
}

}  // namespace chute::provenance
