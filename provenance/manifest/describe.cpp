// The resolved manifest written back as TOML (`chute manifest`, records for humans).
#include <string>

#include "provenance/manifest/keys.hpp"
#include "provenance/manifest/manifest.hpp"

namespace chute::provenance {
std::string describe(const Manifest& m) {
  std::string out = "# Resolved manifest: every key, after defaults, preset and overrides.\n";
  if (!m.preset.empty()) out += "preset = " + quote(m.preset) + "\n";
  std::string section;
  for (const auto& k : manifest_keys()) {
    const auto dot = k.key.find('.');
    const std::string s(k.key.substr(0, dot));
    if (s != section) {
      out += "\n[" + s + "]\n";
      section = s;
    }
    out += std::string(k.key.substr(dot + 1)) + " = " + toml_literal(get_value(m, k.key)) + "\n";
  }
  // Raised limits travel with the text (a sweep's point manifests are written from it);
  // the defaults are left out, so ordinary manifests describe as before.
  const LimitsSection d;
  const LimitsSection& l = m.limits;
  if (l.max_particles != d.max_particles || l.max_steps != d.max_steps ||
      l.max_memory_gib != d.max_memory_gib || l.max_disk_gib != d.max_disk_gib)
    out += "\n[limits]\nmax_particles = " + std::to_string(l.max_particles) +
           "\nmax_steps = " + std::to_string(l.max_steps) +
           "\nmax_memory_gib = " + toml_literal(l.max_memory_gib) +
           "\nmax_disk_gib = " + toml_literal(l.max_disk_gib) + "\n";
  return out;
}

}  // namespace chute::provenance
