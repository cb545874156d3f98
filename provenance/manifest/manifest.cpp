// Reading a TOML manifest: syntax, known keys, kinds and ranges, preset resolution.
#include "provenance/manifest/manifest.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>
#include <tuple>

#include "provenance/manifest/keys.hpp"
#include "provenance/manifest/presets.hpp"
#include "provenance/manifest/size_limits.hpp"
#include "provenance/manifest/toml_value.hpp"

namespace chute::provenance {
namespace {

// Collects every key-level problem so one run of the reader reports all of them, in file
// order (toml++ hands tables over sorted by key, not as written).
class Problems {
 public:
  void add(const toml::source_region& where, std::string text) {
    lines_.push_back({where.begin.line, where.begin.column, std::move(text)});
  }
  void throw_if_any() {
    if (lines_.empty()) return;
    std::stable_sort(lines_.begin(), lines_.end(), [](const Line& a, const Line& b) {
      return std::tie(a.line, a.column) < std::tie(b.line, b.column);
    });
    std::string msg;
    for (const auto& l : lines_) msg += (msg.empty() ? "" : "\n") + l.text;
    throw ManifestError(msg);
  }

 private:
  struct Line {
    toml::source_index line, column;
    std::string text;
  };
  std::vector<Line> lines_;
};

struct UserValue {
  std::string key;
  Value value;
  toml::source_region region;
  std::string where;  // "file:line:col"
};

std::set<std::string> section_names() {
  std::set<std::string> s;
  for (const auto& k : manifest_keys()) s.emplace(k.key.substr(0, k.key.find('.')));
  return s;
}

std::string keys_of_section(const std::string& section) {
  std::string out;
  for (const auto& k : manifest_keys())
    if (k.key.substr(0, k.key.find('.')) == section)
      out += (out.empty() ? "" : ", ") + std::string(k.key.substr(section.size() + 1));
  return out;
}

std::string join(const std::vector<std::string>& v) {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : ", ") + s;
  return out;
}

// The paper preset's box depends on alpha, which the manifest itself may set.
double alpha_for_preset(const std::string& preset, const std::vector<UserValue>& user) {
  Manifest probe;
  for (const auto& u : user)
    if (u.key == "particles.alpha" && set_value(probe, u.key, u.value).empty())
      return probe.particles.alpha;
  for (const auto& e : preset_overrides(preset, probe.particles.alpha))
    if (e.key == "particles.alpha" && set_value(probe, e.key, e.value).empty())
      return probe.particles.alpha;
  return probe.particles.alpha;
}

// [limits]: opt-in bounds on a new run's size, kept out of the canonical manifest.
void read_limits(const toml::table& table, const std::string& source_name, LimitsSection& out,
                 Problems& problems) {
  for (auto&& [key, node] : table) {
    const std::string name(key.str());
    const std::string at = location(source_name, key.source());
    const bool integer = name == "max_particles" || name == "max_steps";
    if (!integer && name != "max_memory_gib" && name != "max_disk_gib") {
      problems.add(key.source(), at + ": unknown key limits." + name +
                                     " (known in [limits]: max_particles, max_steps, "
                                     "max_memory_gib, max_disk_gib)");
      continue;
    }
    double& gib = name == "max_disk_gib" ? out.max_disk_gib : out.max_memory_gib;
    auto v = value_of(node, integer ? ValueKind::Integer : ValueKind::Float);
    const Value* value = std::get_if<Value>(&v);
    // value_of may hand back another kind than asked (an integer key given 1e300 reads
    // as a float): only the kind asked for is taken. (Found by fuzz_manifest.)
    bool ok = false;
    if (const auto* n = value ? std::get_if<std::uint64_t>(value) : nullptr; n && integer) {
      ok = *n > 0;
      (name == "max_particles" ? out.max_particles : out.max_steps) = *n;
    } else if (const auto* g = value ? std::get_if<double>(value) : nullptr; g && !integer) {
      ok = *g > 0.0 && std::isfinite(*g);
      gib = *g;
    } else if (n && !integer) {  // max_memory_gib = 64
      ok = *n > 0;
      gib = static_cast<double>(*n);
    }
    if (!ok)
      problems.add(key.source(), at + ": limits." + name + ": expected " +
                                     (integer ? "an integer > 0" : "a finite float > 0 (GiB)") +
                                     ", got " +
                                     (value ? describe_value(*value) : std::get<std::string>(v)));
  }
}

// What the document says, key by key, before any value is applied.
struct UserManifest {
  std::optional<std::string> preset;  // `preset = ""` is a mistake, not "no preset"
  std::string preset_where;
  std::vector<UserValue> values;
  LimitsSection limits;
};

void read_preset_name(const toml::key& name, const toml::node& node, const std::string& where,
                      UserManifest& out, Problems& problems) {
  if (auto* s = node.as_string()) {
    out.preset = s->get();
    out.preset_where = where;
    return;
  }
  auto v = value_of(node, ValueKind::String);
  const std::string got = std::holds_alternative<Value>(v) ? describe_value(std::get<Value>(v))
                                                           : std::get<std::string>(v);
  problems.add(name.source(), where + ": preset: expected a string naming a preset (" +
                                  join(preset_names()) + "), got " + got);
}

// One [section]: each key must be known, of its kind and in its range. Ranges are per key,
// so they are checked here and reported with the unknown keys.
void read_section(const std::string& top, const toml::table& table, const std::string& source_name,
                  UserManifest& out, Problems& problems) {
  for (auto&& [key, value_node] : table) {
    const std::string full = top + "." + std::string(key.str());
    const std::string at = location(source_name, key.source());
    const KeyInfo* info = find_key(full);
    if (!info) {
      problems.add(key.source(), at + ": unknown key " + full + " (known in [" + top +
                                     "]: " + keys_of_section(top) + ")");
      continue;
    }
    auto v = value_of(value_node, info->kind);
    if (auto* got = std::get_if<std::string>(&v)) {
      problems.add(key.source(), at + ": " + full + ": expected " + std::string(info->expected) +
                                     ", got " + *got);
      continue;
    }
    Manifest scratch;
    if (std::string p = set_value(scratch, full, std::get<Value>(v)); !p.empty()) {
      problems.add(key.source(), at + ": " + full + ": " + p);
      continue;
    }
    out.values.push_back({full, std::get<Value>(std::move(v)), key.source(), at});
  }
}

// Every top-level entry: the preset name, [limits], or one of the key table's sections.
UserManifest read_document(const toml::table& doc, const std::string& source_name,
                           Problems& problems) {
  UserManifest out;
  const std::set<std::string> sections = section_names();
  for (auto&& [name, node] : doc) {
    const std::string where = location(source_name, name.source());
    const std::string top = std::string(name.str());
    if (top == "preset") {
      read_preset_name(name, node, where, out, problems);
      continue;
    }
    if (top == "limits") {
      if (const toml::table* t = node.as_table())
        read_limits(*t, source_name, out.limits, problems);
      else
        problems.add(name.source(), where + ": limits: expected a table [limits]");
      continue;
    }
    if (!sections.count(top)) {
      problems.add(name.source(), where + ": unknown key " + top +
                                      " (known: preset and the sections [" +
                                      join({sections.begin(), sections.end()}) + "])");
      continue;
    }
    if (const toml::table* table = node.as_table())
      read_section(top, *table, source_name, out, problems);
    else
      problems.add(name.source(), where + ": " + top + ": expected a table [" + top + "]");
  }
  return out;
}

// The defaults, then the preset's values, then the manifest's own.
Manifest resolve(const UserManifest& user, Problems& problems) {
  Manifest m;
  if (user.preset) {
    const std::string& name = *user.preset;
    if (!is_preset(name))
      throw ManifestError(user.preset_where + ": preset: unknown preset \"" + name +
                          "\" (known: " + join(preset_names()) + ")");
    m.preset = name;
    for (const auto& e : preset_overrides(name, alpha_for_preset(name, user.values))) {
      // A preset is code, so a bad value is a bug here; still say exactly where.
      if (std::string p = set_value(m, e.key, e.value); !p.empty())
        throw ManifestError(user.preset_where + ": preset \"" + name + "\" sets " + e.key + ": " +
                            p);
    }
  }
  for (const auto& u : user.values)
    if (std::string p = set_value(m, u.key, u.value); !p.empty())
      problems.add(u.region, u.where + ": " + u.key + ": " + p);
  return m;
}

}  // namespace

Manifest parse_manifest(const std::string& toml_text, const std::string& source_name) {
  toml::table doc;
  try {
    doc = toml::parse(toml_text, std::string_view(source_name));
  } catch (const toml::parse_error& e) {
    throw ManifestError(location(source_name, e.source()) +
                        ": TOML syntax error: " + std::string(e.description()));
  }
  Problems problems;
  const UserManifest user = read_document(doc, source_name, problems);
  problems.throw_if_any();
  Manifest m = resolve(user, problems);
  problems.throw_if_any();

  validate_manifest(m, source_name);
  m.limits = user.limits;
  check_size_limits(m, source_name);
  return m;
}

Manifest load_manifest(const std::filesystem::path& file) {
  std::error_code ec;
  if (std::filesystem::exists(file, ec) && !std::filesystem::is_regular_file(file, ec))
    throw ManifestError(file.string() + ": not a regular file (a manifest is a TOML file)");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw ManifestError(file.string() + ": cannot open the manifest");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw ManifestError(file.string() + ": cannot read the manifest");
  return parse_manifest(text.str(), file.string());
}

}  // namespace chute::provenance
