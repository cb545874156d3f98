#include "provenance/manifest/build_info.hpp"

#include <capnp/common.h>
#include <hdf5.h>
#include <zstd.h>

// Generated: build_config.hpp at configure time, git_state.hpp by every build.
#include "build_config.hpp"
#include "git_state.hpp"

namespace chute::provenance {
namespace {

std::string capnp_version() {
  return std::to_string(CAPNP_VERSION_MAJOR) + "." + std::to_string(CAPNP_VERSION_MINOR) + "." +
         std::to_string(CAPNP_VERSION_MICRO);
}

// The shared library actually loaded, which is what shapes the files a run writes.
std::string hdf5_version() {
  unsigned major = 0, minor = 0, release = 0;
  if (H5get_libversion(&major, &minor, &release) < 0) return H5_VERS_INFO;
  return std::to_string(major) + "." + std::to_string(minor) + "." + std::to_string(release);
}

}  // namespace

const BuildInfo& build_info() {
  static const BuildInfo info = [] {
    BuildInfo b;
    b.commit = CHUTE_GIT_COMMIT;
    b.dirty = CHUTE_GIT_DIRTY != 0;
    b.engine_version = CHUTE_ENGINE_VERSION;
    b.compiler = CHUTE_COMPILER;
    b.flags = CHUTE_CXX_FLAGS;
    b.capnp_version = capnp_version();
    b.hdf5_version = hdf5_version();
    b.zstd_version = ZSTD_versionString();
    return b;
  }();
  return info;
}

std::string build_label(const BuildInfo& b) {
  return b.commit.substr(0, 12) + (b.dirty ? "-dirty" : "");
}

}  // namespace chute::provenance
