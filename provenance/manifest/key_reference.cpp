#include "provenance/manifest/key_reference.hpp"

#include <algorithm>

#include "provenance/manifest/manifest.hpp"
#include "provenance/manifest/presets.hpp"

namespace chute::provenance {

Value default_value(std::string_view key) {
  return get_value(Manifest{}, key);
}

std::optional<Value> preset_value(std::string_view name, std::string_view key, double alpha) {
  std::optional<Value> found;
  // A later entry wins, as in the manifest reader.
  for (const auto& e : preset_overrides(name, alpha))
    if (e.key == key) found = e.value;
  return found;
}

std::vector<KeyRules> key_rules(double alpha) {
  std::vector<KeyRules> rows;
  for (const auto& info : manifest_keys()) {
    KeyRules row{info, default_value(info.key), {}};
    for (const auto& name : preset_names())
      row.presets.push_back({name, preset_value(name, info.key, alpha)});
    rows.push_back(std::move(row));
  }
  return rows;
}

std::string fork_column(ForkRule rule) {
  switch (rule) {
    case ForkRule::may_change:
      return "may change";
    case ForkRule::state:
      return "no (state)";
    case ForkRule::start:
      return "no (start)";
    case ForkRule::clock:
      return "smaller (clock)";
  }
  return {};
}

std::string forkable_keys_text() {
  // Sections in canonical order, each with its forkable keys and whether that is all of them.
  struct Section {
    std::string name;
    std::vector<std::string> forkable;
    bool all = true;
  };
  std::vector<Section> sections;
  for (const auto& k : manifest_keys()) {
    const std::string key(k.key), section = key.substr(0, key.find('.'));
    if (sections.empty() || sections.back().name != section) sections.push_back({section, {}});
    if (k.fork == ForkRule::may_change || k.fork == ForkRule::clock)
      sections.back().forkable.push_back(key);
    else
      sections.back().all = false;
  }
  std::string out;
  auto add = [&](const std::string& s) { out += (out.empty() ? "" : ", ") + s; };
  for (const Section& s : sections) {
    if (s.all)
      add(s.name + ".*");
    else
      for (const auto& key : s.forkable) add(key);
  }
  return out;
}

namespace {

// Columns padded to their widest cell, two spaces apart; the last is not padded.
std::string aligned(const std::vector<std::vector<std::string>>& table) {
  std::vector<std::size_t> width;
  for (const auto& row : table) {
    width.resize(std::max(width.size(), row.size()));
    for (std::size_t c = 0; c < row.size(); ++c) width[c] = std::max(width[c], row[c].size());
  }
  std::string out;
  for (const auto& row : table) {
    std::string line;
    for (std::size_t c = 0; c < row.size(); ++c) {
      line += row[c];
      if (c + 1 < row.size()) line += std::string(width[c] - row[c].size() + 2, ' ');
    }
    out += line + "\n";
  }
  return out;
}

}  // namespace

std::string key_reference_text(double alpha) {
  const auto rows = key_rules(alpha);
  std::vector<std::vector<std::string>> table;
  std::vector<std::string> head = {"key", "expected", "default"};
  for (const auto& name : preset_names())
    head.push_back(name == "paper" ? "paper (alpha " + format_float(alpha) + ")" : name);
  head.push_back("fork");
  table.push_back(head);
  for (const auto& r : rows) {
    std::vector<std::string> line = {std::string(r.info.key), std::string(r.info.expected),
                                     toml_literal(r.default_value)};
    for (const auto& p : r.presets) line.push_back(p.value ? toml_literal(*p.value) : "-");
    line.push_back(fork_column(r.info.fork));
    table.push_back(std::move(line));
  }
  std::string legend =
      "Every manifest key: the values it accepts, its default, the value each preset gives it\n"
      "(\"-\": the preset keeps the default) and whether `chute fork --set` may change it.\n"
      "Values are written as a manifest spells them. Resolution order: default, then the\n"
      "preset named by `preset = \"...\"`, then the manifest's own keys.\n"
      "Fork: \"no (state)\" the checkpoint holds the particles and box; \"no (start)\" it\n"
      "describes how the parent started; \"smaller (clock)\" dt may shrink at a fork whose\n"
      "flow time is a whole number of the new steps: the child counts its steps in the new dt.\n"
      "Series (output.*_every, run.checkpoint_every) fall at k * every from the flow start, the\n"
      "same steps in every reproduction; a run.duration that is not a multiple of the profile\n"
      "interval ends between samples (its summary window ends at the last one).\n"
      "The paper preset's box length follows particles.alpha: its column is for alpha " +
      format_float(alpha) + " (--alpha sets another).\n\n";
  return legend + aligned(table);
}

}  // namespace chute::provenance
