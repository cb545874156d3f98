// chute import FILE: verify a bundle and add its run to the store; a damaged or tampered
// bundle is refused with the store unchanged.
#include <cstdio>
#include <string>

#include "cli/store_option.hpp"
#include "cli/verbs.hpp"
#include "provenance/run/bundle.hpp"

namespace chute::cli {

void register_import(CLI::App& app) {
  auto* cmd = app.add_subcommand("import", "Verify a bundle and add its run to the store");
  auto file = std::make_shared<std::string>();
  auto store_flag = std::make_shared<std::optional<std::string>>();
  cmd->add_option("bundle", *file, "Bundle file written by chute export")->required();
  add_store_option(cmd, *store_flag);
  cmd->callback([=] {
    storage::RunStore store = open_store(*store_flag);
    const auto r = provenance::import_bundle(store, *file);
    if (r.already_present)
      std::printf("run %s was already in %s; %zu missing object%s added\n", r.run_id.c_str(),
                  store.root().c_str(), r.objects_added, r.objects_added == 1 ? "" : "s");
    else
      std::printf("imported run %s into %s (%zu object%s added)\n", r.run_id.c_str(),
                  store.root().c_str(), r.objects_added, r.objects_added == 1 ? "" : "s");
    set_exit_code(0);
  });
}

}  // namespace chute::cli
