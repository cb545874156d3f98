// chute manifest MANIFEST.toml: the canonical form (what is hashed) and the run id.
#include <cstdio>

#include "cli/verbs.hpp"
#include "provenance/manifest/build_info.hpp"
#include "provenance/manifest/canonical.hpp"
#include "provenance/run/lammps_start.hpp"
#include "provenance/manifest/manifest.hpp"

namespace chute::cli {

void register_manifest(CLI::App& app) {
  auto* cmd = app.add_subcommand("manifest", "Print a manifest's canonical form and run id");
  auto path = std::make_shared<std::string>();
  cmd->add_option("manifest", *path, "Manifest (TOML)")->required();
  cmd->callback([path] {
    auto m = provenance::load_manifest(*path);
    // The id of a data-file start includes the file's SHA-256, as `chute run` pins it.
    if (provenance::starts_from_lammps_data(m)) m = provenance::pin_lammps_start(m, *path).manifest;
    const std::string canonical = provenance::canonical_text(m, provenance::build_info());
    std::fputs(canonical.c_str(), stdout);
    std::printf("id %s\n", provenance::run_id(canonical).c_str());
    set_exit_code(0);
  });
}

}  // namespace chute::cli
