#include "provenance/manifest/toml_value.hpp"

namespace chute::provenance {

std::variant<Value, std::string> value_of(const toml::node& node, ValueKind kind) {
  if (auto* f = node.as_floating_point()) return Value(f->get());
  if (auto* i = node.as_integer()) {
    if (i->get() >= 0) return Value(static_cast<std::uint64_t>(i->get()));
    // Integer keys are unsigned; a negative integer is only meaningful for a float key.
    if (kind == ValueKind::Float) return Value(static_cast<double>(i->get()));
    return "integer " + std::to_string(i->get());
  }
  if (auto* s = node.as_string()) return Value(s->get());
  if (auto* b = node.as_boolean()) return Value(b->get());
  if (node.is_table()) return std::string("a table");
  if (node.is_array()) return std::string("an array");
  return std::string("a date/time");
}

std::string location(const std::string& source_name, const toml::source_region& where) {
  return source_name + ":" + std::to_string(where.begin.line) + ":" +
         std::to_string(where.begin.column);
}

}  // namespace chute::provenance
