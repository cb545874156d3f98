// What built this binary: part of every run's canonical manifest, so a run id names the
// code as well as the parameters.
#pragma once

#include <string>

namespace chute::provenance {

struct BuildInfo {
  std::string commit;          // git HEAD at build time; "unknown" outside a git checkout
  bool dirty = true;           // the tree differed from `commit` (or there was no commit)
  std::string engine_version;  // the CMake project version
  std::string compiler;        // "GNU 12.2.0"
  std::string flags;           // CMAKE_CXX_FLAGS + build-type flags + determinism flags
  std::string capnp_version;   // compiled against (Cap'n Proto has no runtime query)
  std::string hdf5_version;    // the library loaded at run time
  std::string zstd_version;    // the library loaded at run time
};

// This binary's build info; computed once.
const BuildInfo& build_info();

// The build in a few characters, as a log's `advanced` records name it: the commit's first
// 12 hex digits, "-dirty" appended if the tree was modified ("unknown" outside git).
std::string build_label(const BuildInfo& b = build_info());

}  // namespace chute::provenance
