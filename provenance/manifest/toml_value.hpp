// Reading manifest values out of toml++ nodes (internal to provenance).
#pragma once

#include <string>
#include <variant>

#include <toml++/toml.h>

#include "provenance/manifest/keys.hpp"

namespace chute::provenance {

// The node as a Value for a key of `kind`, or, for a node no such key can hold (a negative
// integer for the seed, an array, a table, a date), the "got ..." text for the message.
std::variant<Value, std::string> value_of(const toml::node& node, ValueKind kind);

// "file:line:col" of a node, as compilers and editors print locations.
std::string location(const std::string& source_name, const toml::source_region& where);

}  // namespace chute::provenance
