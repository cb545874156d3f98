// Named parameter sets a manifest can start from (`preset = "paper"`).
//
// A preset is a list of (key, value) overrides applied on top of the Manifest defaults;
// the manifest's own keys then override the preset. Values go through the same key
// registry and validation as a manifest's, so a preset cannot smuggle in a bad value.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "provenance/manifest/keys.hpp"

namespace chute::provenance {

struct PresetEntry {
  std::string key;  // full dotted key, "geometry.length"
  Value value;
};

// Known preset names, sorted.
std::vector<std::string> preset_names();

bool is_preset(std::string_view name);

// One line saying what the preset is for.
std::string preset_summary(std::string_view name);

// The overrides of preset `name` for a manifest whose particles.alpha is `alpha`: the
// paper's box length depends on the size ratio, so the caller resolves alpha first.
// Throws std::invalid_argument listing the known presets if `name` is not one.
std::vector<PresetEntry> preset_overrides(std::string_view name, double alpha);

}  // namespace chute::provenance
