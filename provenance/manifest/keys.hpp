// The manifest's key registry: every parameter a manifest can set, by full dotted key.
//
// One table drives the TOML reader, the `--set` overrides, the canonical form and its
// parser, so a key added to the Manifest struct and to this table is read, validated,
// hashed and round-tripped everywhere at once.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "provenance/manifest/manifest.hpp"

namespace chute::provenance {

// A parameter value. Floats are doubles; the only integer (the seed) is unsigned.
using Value = std::variant<double, std::uint64_t, std::string, bool>;

enum class ValueKind { Float, Integer, String, Boolean };

// Whether a fork (provenance/run/fork.hpp) may change a key, and if not, why: a fork continues
// its parent's checkpoint, so what that state or the parent's start fixed stays.
enum class ForkRule {
  may_change,  // contact law, angle, duration, checkpoint and output cadence
  state,       // the particles and the box are in the checkpoint
  start,       // how the parent began (pile layout, data file, settling)
  clock,       // run.dt: flow time is counted in steps of dt
};

struct KeyInfo {
  std::string_view key;  // "run.dt"
  ValueKind kind;
  std::string_view expected;  // "a float > 0": completes "expected ..." in messages
  ForkRule fork;
  // Added after runs were published: its canonical line is written only when the value
  // differs from the default, so every earlier record's text still parses and keeps its id.
  bool canonical_when_set = false;
};

// Why a key under `rule` cannot change at a fork; empty for ForkRule::may_change.
std::string fork_refusal(ForkRule rule);

// Every key, sorted by full dotted key (the canonical order).
const std::vector<KeyInfo>& manifest_keys();

// Null if `key` is not a manifest key.
const KeyInfo* find_key(std::string_view key);

// The value of `key` in `m`; `key` must be a manifest key (else std::out_of_range).
Value get_value(const Manifest& m, std::string_view key);

// Checks kind and range, then stores the value. Returns an empty string on success, else
// the problem as "expected <...>, got <...>" (the caller adds file and key). A -0.0 is
// stored as +0.0 so the two spellings of zero give one run id.
std::string set_value(Manifest& m, std::string_view key, const Value& value);

// "float 0.001", "integer 3", "string \"abc\"", "boolean true": the "got" part of messages.
std::string describe_value(const Value& v);

// The value as a TOML literal, the one writer of manifest values (`chute manifest`, a
// fork's recorded changes): floats as the shortest decimal that reads back to the same
// bits, kept visibly floats ("2" -> "2.0"), strings quoted.
std::string toml_literal(const Value& v);

// A TOML basic string: quotes, with \" \\ and \u00XX for control characters.
std::string quote(const std::string& s);

// Shortest decimal text that reads back as the same double (std::to_chars).
std::string format_float(double v);

// The finite number that is the whole of `text` ("0.5", "2e-3"); nullopt for anything
// else (empty, trailing characters, nan, inf). For command-line values.
std::optional<double> parse_float(const std::string& text);

}  // namespace chute::provenance
