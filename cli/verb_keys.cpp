// chute keys: every manifest key with its range, default, preset values and fork rule.
#include <cstdio>
#include <memory>

#include "cli/option_checks.hpp"
#include "cli/verbs.hpp"
#include "provenance/key_reference.hpp"
#include "provenance/manifest.hpp"

namespace chute::cli {

void register_keys(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "keys", "List every manifest key: accepted values, default, presets, fork rule");
  auto alpha = std::make_shared<double>(provenance::Manifest{}.particles.alpha);
  cmd->add_option("--alpha", *alpha, "Size ratio at which to show the paper preset")
      ->check(finite_number_at_least(1.0));
  cmd->callback([alpha] {
    std::fputs(provenance::key_reference_text(*alpha).c_str(), stdout);
    set_exit_code(0);
  });
}

}  // namespace chute::cli
