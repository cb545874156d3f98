// Whether a run folder of a store is what it claims to be, for verbs that look at many runs
// (`chute ls`) and must report one damaged run without hiding the others, and for verbs that
// continue a run (`chute resume`), which must not take a renamed or altered folder as genuine.
#pragma once

#include <functional>
#include <optional>
#include <string>

#include "storage/checkpoint.hpp"
#include "storage/run_store.hpp"

namespace chute::provenance {

// What is wrong with run folder `id`: its log cannot be read or folded, it is another
// run's (a renamed folder), its manifest does not hash to its id, or its profiles.h5 is not
// the file its log published last. nullopt if nothing is.
std::optional<std::string> run_damage(const storage::RunStore& store, const std::string& id);

// Throws storage::CorruptDataError if `status`, read from folder `id`, is another run's or
// its manifest does not hash to its id.
void require_genuine(const storage::RunStatus& status, const std::string& id);

struct IntactCheckpoint {
  storage::CheckpointRef ref;
  storage::Checkpoint checkpoint;  // read and verified against ref.digest
};

// The checkpoint a resume starts from: the latest whose object reads back intact and holds
// the recorded digest. An unreadable later one is reported through `notice` and skipped
// (and rewritten when the run passes its step again). Throws the latest checkpoint's error
// if none is intact.
IntactCheckpoint intact_checkpoint(const storage::RunStore& store,
                                         const storage::RunStatus& status,
                                         const std::function<void(const std::string&)>& notice);

}  // namespace chute::provenance
