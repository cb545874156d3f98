// What a run's profiles.h5 says about the run it belongs to: the canonical manifest text
// (the bytes whose SHA-256 is the run id), the code version recorded in it and, for a
// fork, the parent. So the file alone tells a demo run from a paper run.
#pragma once

#include <string>

#include "provenance/manifest/build_info.hpp"
#include "storage/profiles_h5.hpp"

namespace chute::provenance {

// "<commit>[-dirty] (engine <v>; <compiler>; flags <flags>; capnp <v>, hdf5 <v>, zstd <v>)".
std::string code_version_text(const BuildInfo& code);

// Sets meta.run_id, manifest, code_version, parent_run and parent_step from the run's
// canonical text (throws ManifestError if it is not canonical).
void set_run_identity(storage::ProfilesMeta& meta, const std::string& canonical);

}  // namespace chute::provenance
