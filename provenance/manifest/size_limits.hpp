// How big a run is, estimated from its manifest before anything is allocated, and the
// limits a new run must respect. A few characters of TOML (geometry.length = 1e300, a
// 1e6 x 1e6 base, run.dt = 5e-324) must end in a clear refusal naming the key, not in
// bad_alloc after 10 GB or a settling stage that never ends. The limits are generous for
// the paper's systems; a user who means a bigger run raises them in [limits], which is
// not part of the canonical manifest (it changes what is allowed, not what is computed).
#pragma once

#include <string>

#include "provenance/manifest/manifest.hpp"

namespace chute::provenance {

struct SizeEstimate {
  double particles = 0.0;     // frozen base plus mobile blocks (built pile)
  double steps = 0.0;         // settling bound plus flow
  double profile_bins = 0.0;  // bins of the profile grid
  double memory_bytes = 0.0;  // particles, neighbour data and the profiles held at once
  double disk_bytes = 0.0;    // checkpoints, snapshots and the profile file, written in all
};

SizeEstimate estimate_size(const Manifest& m);

// Throws ManifestError("<source>: ...") with the estimate, the limit and the key to change
// when the run exceeds m.limits.
void check_size_limits(const Manifest& m, const std::string& source_name);

}  // namespace chute::provenance
