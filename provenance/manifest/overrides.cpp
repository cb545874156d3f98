// `section.key=value` assignments on a resolved manifest (`chute fork --set`).
#include <optional>
#include <string>

#include "provenance/manifest/keys.hpp"
#include "provenance/manifest/manifest.hpp"
#include "provenance/manifest/toml_value.hpp"

namespace chute::provenance {
namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

// The text as the TOML value of a one-key table; null unless it is exactly one value
// (a newline smuggling in a second key does not count).
std::optional<toml::table> parse_value_text(const std::string& text) {
  try {
    toml::table t = toml::parse("v = " + text, std::string_view("--set"));
    if (t.size() == 1) return t;
  } catch (const toml::parse_error&) {
  }
  return std::nullopt;
}

}  // namespace

Manifest with_overrides(const Manifest& m, const std::vector<std::string>& assignments) {
  Manifest out = m;
  for (const auto& a : assignments) {
    const std::string where = "--set \"" + a + "\"";
    const auto eq = a.find('=');
    if (eq == std::string::npos) throw ManifestError(where + ": expected section.key=value");
    const std::string key = trim(a.substr(0, eq));
    const std::string text = trim(a.substr(eq + 1));
    if (key == "preset")
      throw ManifestError(where +
                          ": preset cannot be set on a resolved manifest; set the "
                          "keys themselves");
    const KeyInfo* info = find_key(key);
    if (!info) throw ManifestError(where + ": unknown key " + key);

    // The value is TOML so `1e-4`, `true` and `"xyz"` mean what they mean in a manifest;
    // a shell strips quotes easily, so a bare word for a string key is that string.
    std::variant<Value, std::string> v;
    if (auto t = parse_value_text(text)) {
      v = value_of(*t->get("v"), info->kind);
    } else if (info->kind == ValueKind::String && !text.empty()) {
      v = Value(text);
    } else {
      throw ManifestError(where + ": " + key + ": expected " + std::string(info->expected) +
                          ", got unparsable text \"" + text + "\"");
    }
    if (auto* got = std::get_if<std::string>(&v))
      throw ManifestError(where + ": " + key + ": expected " + std::string(info->expected) +
                          ", got " + *got);
    if (std::string p = set_value(out, key, std::get<Value>(v)); !p.empty())
      throw ManifestError(where + ": " + key + ": " + p);
  }
  // Cross-key rules (box size, time step) see the manifest after all assignments, so
  // changing alpha and the box length together is one consistent fork.
  validate_manifest(out, "--set");
  return out;
}

}  // namespace chute::provenance
