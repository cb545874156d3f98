// RUN and RUN@STEP as users write them on the command line (`chute fork`, `digest`,
// `export-lammps`): a run id or a prefix of one, optionally '@' and a checkpointed step.
// One parser and one checkpoint lookup, so every verb takes and refuses the same texts
// with the same words.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "storage/run_status.hpp"

namespace chute::provenance {

struct RunReference {
  std::string run;                   // the id or prefix as written (not yet resolved)
  std::optional<std::uint64_t> step;  // after '@', in whole steps
};

// Throws std::invalid_argument naming the text for an empty run, or a step that is not
// whole digits ("@abc", "@12x", "@-1", "@"). With `step_required`, "RUN" alone is refused.
RunReference parse_run_reference(const std::string& text, bool step_required = false);

// The checkpoint `status` recorded at `step`; std::runtime_error naming the run and listing
// its checkpointed steps if there is none.
storage::CheckpointRef checkpoint_at_step(const storage::RunStatus& status, std::uint64_t step);

}  // namespace chute::provenance
