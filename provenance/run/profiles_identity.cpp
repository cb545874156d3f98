#include "provenance/run/profiles_identity.hpp"

#include "provenance/manifest/canonical.hpp"

namespace chute::provenance {

std::string code_version_text(const BuildInfo& c) {
  return c.commit + (c.dirty ? "-dirty" : "") + " (engine " + c.engine_version + "; " + c.compiler +
         "; flags " + c.flags + "; capnp " + c.capnp_version + ", hdf5 " + c.hdf5_version +
         ", zstd " + c.zstd_version + ")";
}

void set_run_identity(storage::ProfilesMeta& meta, const std::string& canonical) {
  const CanonicalRecord record = parse_canonical(canonical, "run " + meta.run_id);
  meta.run_id = run_id(canonical);
  meta.manifest = canonical;
  meta.code_version = code_version_text(record.code);
  meta.parent_run = record.fork ? record.fork->parent_run : std::string();
  meta.parent_step = record.fork ? record.fork->parent_step : 0;
}

}  // namespace chute::provenance
