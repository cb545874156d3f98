// chute keys [--json]: every manifest key with its range, default, preset values and fork
// rule. --json: one array of objects, values as JSON numbers, strings and booleans.
#include <cstdio>
#include <memory>

#include "cli/json_text.hpp"
#include "cli/option_checks.hpp"
#include "cli/verbs.hpp"
#include "provenance/manifest/key_reference.hpp"
#include "provenance/manifest/manifest.hpp"

namespace chute::cli {

namespace {

std::string value_json(const provenance::Value& v) {
  if (const auto* d = std::get_if<double>(&v)) return json_number(*d);
  if (const auto* n = std::get_if<std::uint64_t>(&v)) return std::to_string(*n);
  if (const auto* b = std::get_if<bool>(&v)) return *b ? "true" : "false";
  return json_string(std::get<std::string>(v));
}

std::string kind_name(provenance::ValueKind k) {
  switch (k) {
    case provenance::ValueKind::Float:
      return "float";
    case provenance::ValueKind::Integer:
      return "integer";
    case provenance::ValueKind::String:
      return "string";
    case provenance::ValueKind::Boolean:
      return "boolean";
  }
  return "?";
}

std::string keys_json(double alpha) {
  JsonArray out(",\n ");
  for (const auto& r : provenance::key_rules(alpha)) {
    JsonObject presets;
    for (const auto& p : r.presets) presets.raw(p.preset, p.value ? value_json(*p.value) : "null");
    out.add(JsonObject()
                .text("key", r.info.key)
                .text("kind", kind_name(r.info.kind))
                .text("expected", r.info.expected)
                .raw("default", value_json(r.default_value))
                .raw("presets", presets.str())
                .text("fork", provenance::fork_column(r.info.fork))
                .str());
  }
  return out.str();
}

}  // namespace

void register_keys(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "keys", "List every manifest key: accepted values, default, presets, fork rule");
  auto alpha = std::make_shared<double>(provenance::Manifest{}.particles.alpha);
  auto json = std::make_shared<bool>(false);
  cmd->add_option("--alpha", *alpha, "Size ratio at which to show the paper preset")
      ->check(finite_number_at_least(1.0));
  cmd->add_flag("--json", *json,
                "One JSON array: key, kind, expected, default, presets (null: the default), fork");
  cmd->callback([alpha, json] {
    if (*json)
      std::printf("%s\n", keys_json(*alpha).c_str());
    else
      std::fputs(provenance::key_reference_text(*alpha).c_str(), stdout);
    set_exit_code(0);
  });
}

}  // namespace chute::cli
