// The canonical form of a manifest and the run id.
//
// Canonical text, format v1 (every line ends in '\n'):
//   chute canonical manifest v1
//   <key> = <value>        every manifest key, after defaults and preset, sorted by key
//   [code]
//   <field> = <value>      the BuildInfo fields, sorted by name
// Floats are their IEEE-754 bits ("f64:0x3f0a36e2eb1c432d"), never decimal text, so no
// printing or parsing routine can blur two values into one; integers are decimal, strings
// TOML basic strings, booleans true/false. The text holds no preset name and no comments:
// two manifests that resolve to the same values are the same run.
//
// The run id is the SHA-256 of these bytes, so `sha256sum` of a stored canonical file
// reproduces it.
#pragma once

#include <string>

#include "provenance/build_info.hpp"
#include "provenance/manifest.hpp"

namespace chute::provenance {

// The parameter lines alone (what a run computes, whatever built it).
std::string parameters_text(const Manifest& m);
// The [code] part: the header line and one line per BuildInfo field.
std::string code_text(const BuildInfo& code);
// The full canonical text.
std::string canonical_text(const Manifest& m, const BuildInfo& code);

// Lower-case hex SHA-256 of `canonical`.
std::string run_id(const std::string& canonical);
// run_id(canonical_text(m, code)).
std::string manifest_run_id(const Manifest& m, const BuildInfo& code = build_info());

struct CanonicalRecord {
  Manifest manifest;  // preset empty: the canonical form does not record it
  BuildInfo code;
};

// Reads a canonical text back, e.g. to reproduce a run from its record. Accepts only the
// exact canonical bytes (canonical_text of the result equals `text`) and a manifest that
// passes validate_manifest; throws ManifestError naming `source_name` and the line.
CanonicalRecord parse_canonical(const std::string& text, const std::string& source_name);

}  // namespace chute::provenance
