// Every rule of every manifest key in one place, as a user reads them: its kind and range,
// its default, the value each preset gives it, whether a fork may change it, and how it is
// written back into a manifest (`chute keys`).
//
// Nothing here is a second copy: the kind, range and fork rule are the key table's
// (provenance/manifest/keys.hpp), the default is the Manifest struct's own initializer, the preset
// values are the presets' entries (provenance/manifest/presets.hpp), and every value is spelled by
// the one TOML writer, toml_literal.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "provenance/manifest/keys.hpp"

namespace chute::provenance {

struct PresetColumn {
  std::string preset;
  std::optional<Value> value;  // nullopt: the preset leaves the key at its default
};

struct KeyRules {
  KeyInfo info;  // key, kind, range ("expected ..."), fork rule
  Value default_value;
  std::vector<PresetColumn> presets;  // one per preset, in preset_names() order
};

// The value of `key` in a default-constructed Manifest. `key` must be a manifest key.
Value default_value(std::string_view key);

// The value preset `name` gives `key` for particles.alpha = `alpha`; nullopt if the preset
// leaves it at the default. Throws std::invalid_argument for an unknown preset.
std::optional<Value> preset_value(std::string_view name, std::string_view key, double alpha);

// Every key in canonical order, the paper preset resolved at `alpha` (its box length
// depends on the size ratio).
std::vector<KeyRules> key_rules(double alpha);

// "may change", or "no (state)", "no (start)", "smaller (clock)": the fork column.
std::string fork_column(ForkRule rule);

// The keys a fork may change, a whole section as "section.*": "contact.*, output.*,
// run.angle_deg, ..." (the help of `chute fork --set`).
std::string forkable_keys_text();

// The rules as an aligned text table with a legend: what `chute keys` prints.
std::string key_reference_text(double alpha);

}  // namespace chute::provenance
