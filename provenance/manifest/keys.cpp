#include "provenance/manifest/keys.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>

#include "storage/lammps_data.hpp"

namespace chute::provenance {
namespace {

using FieldPtr = std::variant<double*, std::uint64_t*, std::string*, bool*>;

// The address of section S, field F of a manifest, as a non-type template so each table
// row is a plain function pointer (no macros, no per-key lambdas).
template <auto S, auto F>
FieldPtr field_of(Manifest& m) {
  return &((m.*S).*F);
}

struct KeySpec {
  KeyInfo info;
  FieldPtr (*field)(Manifest&);
  // Range test on the stored representation; null: any value of the right kind.
  bool (*float_ok)(double) = nullptr;
  bool (*string_ok)(const std::string&) = nullptr;
};

constexpr auto P = &Manifest::particles;
constexpr auto G = &Manifest::geometry;
constexpr auto R = &Manifest::run;
constexpr auto O = &Manifest::output;
constexpr auto I = &Manifest::initial;

bool positive(double v) {
  return v > 0.0;
}
bool non_negative(double v) {
  return v >= 0.0;
}
bool unit_closed(double v) {
  return v >= 0.0 && v <= 1.0;
}
bool unit_half_open(double v) {
  return v >= 0.0 && v < 1.0;
}
bool unit_open(double v) {
  return v > 0.0 && v < 1.0;
}

constexpr ValueKind F = ValueKind::Float;

// "" or exactly 64 lowercase hex digits: the form of every digest in Chute.
bool empty_or_sha256(const std::string& s) {
  if (s.empty()) return true;
  return s.size() == 64 && std::all_of(s.begin(), s.end(), [](char c) {
           return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f');
         });
}

// Comma-separated LAMMPS types >= 1 without repeats, e.g. "1,3" (may be empty). TOML
// arrays are not manifest values, so the list is a string.
bool type_list(const std::string& s) {
  try {
    storage::parse_type_list(s);
    return true;
  } catch (const std::invalid_argument&) {
    return false;
  }
}

// The contact.* keys, one per row of core::kContactParamRules (the ranges are the engine's,
// stated there once). Row I's field, as a plain function pointer like field_of's.
template <std::size_t I>
FieldPtr contact_field(Manifest& m) {
  return &(m.contact.*(core::kContactParamRules[I].field));
}

// "contact." + the rule's name, kept for the program's life (KeyInfo holds a view of it).
std::string_view contact_key(std::size_t i) {
  static const auto keys = [] {
    std::array<std::string, core::kContactParamRules.size()> k;
    for (std::size_t j = 0; j < k.size(); ++j)
      k[j] = "contact." + std::string(core::kContactParamRules[j].name);
    return k;
  }();
  return keys[i];
}

template <std::size_t... I>
std::vector<KeySpec> contact_keys(std::index_sequence<I...>) {
  return {KeySpec{{contact_key(I), F, core::kContactParamRules[I].expected, ForkRule::may_change},
                  contact_field<I>,
                  core::kContactParamRules[I].allowed}...};
}

// Sorted by key at first use (the canonical order); the listing order here follows the
// Manifest struct so a missing field is easy to spot (the contact keys come from
// contact_keys, after the geometry).
std::vector<KeySpec> make_table() {
  std::vector<KeySpec> t = {
      {{"particles.alpha", F, "a float >= 1", ForkRule::state},
       field_of<P, &ParticlesSection::alpha>,
       [](double v) { return v >= 1.0; }},
      {{"particles.coarse_mass_fraction", F, "a float in [0, 1]", ForkRule::state},
       field_of<P, &ParticlesSection::coarse_mass_fraction>,
       unit_closed},
      {{"particles.size_spread", F, "a float in [0, 0.5)", ForkRule::state},
       field_of<P, &ParticlesSection::size_spread>,
       [](double v) { return v >= 0.0 && v < 0.5; }},
      {{"particles.seed", ValueKind::Integer, "an integer in [0, 2^63)", ForkRule::state},
       field_of<P, &ParticlesSection::seed>},

      {{"geometry.length", F, "a float > 0", ForkRule::state},
       field_of<G, &GeometrySection::length>,
       positive},
      {{"geometry.width", F, "a float > 0", ForkRule::state},
       field_of<G, &GeometrySection::width>,
       positive},
      {{"geometry.resting_height", F, "a float > 0", ForkRule::state},
       field_of<G, &GeometrySection::resting_height>,
       positive},
      {{"geometry.base_coarse_coverage", F, "a float in [0, 1)", ForkRule::state},
       field_of<G, &GeometrySection::base_coarse_coverage>,
       unit_half_open},
      {{"geometry.base_diameter", F, "a float in [0.5, 4], units of d", ForkRule::state, true},
       field_of<G, &GeometrySection::base_diameter>,
       [](double v) { return v >= 0.5 && v <= 4.0; }},
      {{"geometry.base_layout", ValueKind::String,
        "one of \"jittered\", \"hexagonal\", \"square\"", ForkRule::state, true},
       field_of<G, &GeometrySection::base_layout>,
       nullptr,
       [](const std::string& s) { return s == "jittered" || s == "hexagonal" || s == "square"; }},

      {{"run.angle_deg", F, "a float in [0, 90)", ForkRule::may_change},
       field_of<R, &RunSection::angle_deg>,
       [](double v) { return v >= 0.0 && v < 90.0; }},
      {{"run.dt", F, "a float > 0", ForkRule::clock}, field_of<R, &RunSection::dt>, positive},
      {{"run.duration", F, "a float >= 0", ForkRule::may_change},
       field_of<R, &RunSection::duration>,
       non_negative},
      {{"run.checkpoint_every", F, "a float >= 0", ForkRule::may_change},
       field_of<R, &RunSection::checkpoint_every>,
       non_negative},
      {{"run.settle_max_time", F, "a float >= 0", ForkRule::start},
       field_of<R, &RunSection::settle_max_time>,
       non_negative},
      {{"run.settle_kinetic_energy", F, "a float > 0", ForkRule::start},
       field_of<R, &RunSection::settle_kinetic_energy>,
       positive},

      {{"output.profile_every", F, "a float >= 0", ForkRule::may_change},
       field_of<O, &OutputSection::profile_every>,
       non_negative},
      {{"output.bin_width", F, "a float > 0", ForkRule::may_change},
       field_of<O, &OutputSection::bin_width>,
       positive},
      {{"output.variance_bin_width", F, "a float > 0", ForkRule::may_change},
       field_of<O, &OutputSection::variance_bin_width>,
       positive},
      {{"output.average_window", F, "a float >= 0", ForkRule::may_change},
       field_of<O, &OutputSection::average_window>,
       non_negative},
      {{"output.kinetic_energy_every", F, "a float >= 0", ForkRule::may_change},
       field_of<O, &OutputSection::kinetic_energy_every>,
       non_negative},
      {{"output.snapshot_every", F, "a float >= 0", ForkRule::may_change},
       field_of<O, &OutputSection::snapshot_every>,
       non_negative},
      {{"output.snapshot_format", ValueKind::String, "one of \"dump\", \"xyz\"",
        ForkRule::may_change},
       field_of<O, &OutputSection::snapshot_format>,
       nullptr,
       [](const std::string& s) { return s == "dump" || s == "xyz"; }},
      {{"output.snapshot_compress", ValueKind::Boolean, "a boolean", ForkRule::may_change},
       field_of<O, &OutputSection::snapshot_compress>},
      {{"output.bagnold_phi0", F, "a float in (0, 1)", ForkRule::may_change},
       field_of<O, &OutputSection::bagnold_phi0>,
       unit_open},
      {{"output.burst_factor", F, "a float > 1", ForkRule::may_change},
       field_of<O, &OutputSection::burst_factor>,
       [](double v) { return v > 1.0; }},
      {{"output.summation", ValueKind::String, "one of \"id-order\", \"exact\"",
        ForkRule::may_change, true},
       field_of<O, &OutputSection::summation>,
       nullptr,
       [](const std::string& s) { return s == "id-order" || s == "exact"; }},

      {{"initial.layout", ValueKind::String, "one of \"stacked\", \"inverted\", \"mixed\"",
        ForkRule::start},
       field_of<I, &InitialSection::layout>,
       nullptr,
       [](const std::string& s) { return s == "stacked" || s == "inverted" || s == "mixed"; }},
      {{"initial.lammps_data", ValueKind::String, "a path to a LAMMPS data file, or \"\"",
        ForkRule::start},
       field_of<I, &InitialSection::lammps_data>},
      {{"initial.lammps_data_sha256", ValueKind::String,
        "\"\" or a SHA-256 as 64 lowercase hex digits", ForkRule::start},
       field_of<I, &InitialSection::lammps_data_sha256>,
       nullptr,
       empty_or_sha256},
      {{"initial.fine_types", ValueKind::String, "comma-separated LAMMPS types, e.g. \"1,3\"",
        ForkRule::start},
       field_of<I, &InitialSection::fine_types>,
       nullptr,
       type_list},
      {{"initial.coarse_types", ValueKind::String, "comma-separated LAMMPS types, e.g. \"2,4\"",
        ForkRule::start},
       field_of<I, &InitialSection::coarse_types>,
       nullptr,
       type_list},
      {{"initial.frozen_types", ValueKind::String, "comma-separated LAMMPS types, e.g. \"3,4\"",
        ForkRule::start},
       field_of<I, &InitialSection::frozen_types>,
       nullptr,
       type_list},
  };
  const std::vector<KeySpec> contact =
      contact_keys(std::make_index_sequence<core::kContactParamRules.size()>{});
  t.insert(t.end(), contact.begin(), contact.end());
  std::sort(t.begin(), t.end(),
            [](const KeySpec& a, const KeySpec& b) { return a.info.key < b.info.key; });
  return t;
}

const std::vector<KeySpec>& table() {
  static const std::vector<KeySpec> t = make_table();
  return t;
}

const KeySpec* find_spec(std::string_view key) {
  const auto& t = table();
  auto it = std::lower_bound(t.begin(), t.end(), key,
                             [](const KeySpec& s, std::string_view k) { return s.info.key < k; });
  return (it != t.end() && it->info.key == key) ? &*it : nullptr;
}

const KeySpec& spec_or_throw(std::string_view key) {
  const KeySpec* s = find_spec(key);
  if (!s) throw std::out_of_range("not a manifest key: " + std::string(key));
  return *s;
}

}  // namespace

const std::vector<KeyInfo>& manifest_keys() {
  static const std::vector<KeyInfo> keys = [] {
    std::vector<KeyInfo> k;
    for (const auto& s : table()) k.push_back(s.info);
    return k;
  }();
  return keys;
}

const KeyInfo* find_key(std::string_view key) {
  const KeySpec* s = find_spec(key);
  return s ? &s->info : nullptr;
}

Value get_value(const Manifest& m, std::string_view key) {
  // The table's accessors take a mutable manifest so one pointer serves reads and writes;
  // this read never writes through it.
  FieldPtr p = spec_or_throw(key).field(const_cast<Manifest&>(m));
  return std::visit([](auto* field) { return Value(*field); }, p);
}

std::string set_value(Manifest& m, std::string_view key, const Value& value) {
  const KeySpec& spec = spec_or_throw(key);
  const std::string expected = "expected " + std::string(spec.info.expected);
  const std::string mismatch = expected + ", got " + describe_value(value);
  FieldPtr p = spec.field(m);

  if (auto** f = std::get_if<double*>(&p)) {
    double v;
    // An integer literal for a float key is the same number: `1` == `1.0`.
    if (auto* d = std::get_if<double>(&value))
      v = *d;
    else if (auto* i = std::get_if<std::uint64_t>(&value))
      v = static_cast<double>(*i);
    else
      return mismatch;
    if (!std::isfinite(v) || (spec.float_ok && !spec.float_ok(v))) return mismatch;
    **f = (v == 0.0) ? 0.0 : v;
    return {};
  }
  if (auto** f = std::get_if<std::uint64_t*>(&p)) {
    auto* i = std::get_if<std::uint64_t>(&value);
    // TOML integers are signed 64-bit: keep every seed writable back into a manifest.
    if (!i || *i > static_cast<std::uint64_t>(INT64_MAX)) return mismatch;
    **f = *i;
    return {};
  }
  if (auto** f = std::get_if<std::string*>(&p)) {
    auto* s = std::get_if<std::string>(&value);
    if (!s || (spec.string_ok && !spec.string_ok(*s))) return mismatch;
    **f = *s;
    return {};
  }
  auto** f = std::get_if<bool*>(&p);
  auto* b = std::get_if<bool>(&value);
  if (!b) return mismatch;
  **f = *b;
  return {};
}

std::string fork_refusal(ForkRule rule) {
  switch (rule) {
    case ForkRule::may_change:
      return {};
    case ForkRule::state:
      return "the parent's checkpoint fixes the particles and the box";
    case ForkRule::start:
      return "it describes how the parent started, which a fork does not repeat";
    case ForkRule::clock:
      return {};  // may shrink; plan_fork checks how (provenance/run/fork.hpp)
  }
  return {};
}

std::string toml_literal(const Value& v) {
  struct Literal {
    std::string operator()(double d) const {
      std::string s = format_float(d);
      // Keep float keys visibly floats: "2" -> "2.0" (both read back as the same value).
      // Stored floats are finite, so "inf"/"nan" (the 'n') never reach here.
      if (s.find_first_of(".en") == std::string::npos) s += ".0";
      return s;
    }
    std::string operator()(std::uint64_t i) const { return std::to_string(i); }
    std::string operator()(const std::string& s) const { return quote(s); }
    std::string operator()(bool b) const { return b ? "true" : "false"; }
  };
  return std::visit(Literal{}, v);
}

std::string quote(const std::string& s) {
  static const char* hex = "0123456789abcdef";
  std::string out = "\"";
  for (unsigned char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += static_cast<char>(c);
    } else if (c < 0x20 || c == 0x7f) {
      out += "\\u00";
      out += hex[c >> 4];
      out += hex[c & 15];
    } else {
      out += static_cast<char>(c);
    }
  }
  return out + "\"";
}

std::string format_float(double v) {
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::optional<double> parse_float(const std::string& text) {
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    return std::nullopt;
  }
  if (used != text.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::string describe_value(const Value& v) {
  struct Describe {
    std::string operator()(double d) const { return "float " + format_float(d); }
    std::string operator()(std::uint64_t i) const { return "integer " + std::to_string(i); }
    // A long value is shown by its start and length: it is the key that matters here.
    std::string operator()(const std::string& s) const {
      if (s.size() <= 120) return "string " + quote(s);
      return "string " + quote(s.substr(0, 100)) + "... (" + std::to_string(s.size()) +
             " characters)";
    }
    std::string operator()(bool b) const { return b ? "boolean true" : "boolean false"; }
  };
  return std::visit(Describe{}, v);
}

}  // namespace chute::provenance
