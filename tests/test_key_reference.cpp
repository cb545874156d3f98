// The key reference (`chute keys`): every key's default, preset values and fork rule,
// read from the one place each lives.
#include <algorithm>
#include <catch2/catch.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "provenance/manifest/key_reference.hpp"
#include "provenance/manifest/manifest.hpp"
#include "provenance/manifest/presets.hpp"

using namespace chute;
using namespace chute::provenance;
using Catch::Matchers::Contains;

TEST_CASE("every key's default is the Manifest's own and lies in its range", "[keys]") {
  const Manifest defaults;
  for (const auto& row : key_rules(2.0)) {
    INFO(row.info.key);
    CHECK(row.default_value == get_value(defaults, row.info.key));
    Manifest scratch;
    CHECK(set_value(scratch, row.info.key, row.default_value).empty());
  }
}

TEST_CASE("the preset columns are what parsing a manifest with that preset gives", "[keys]") {
  // The paper preset at two size ratios (its box follows alpha, which the manifest sets);
  // the others as they are (they fix alpha themselves).
  struct Case {
    std::string preset;
    std::optional<double> alpha;
  };
  std::vector<Case> cases = {{"paper", 2.0}, {"paper", 8.0}};
  for (const auto& name : preset_names())
    if (name != "paper") cases.push_back({name, std::nullopt});
  for (const auto& c : cases) {
    std::string text = "preset = \"" + c.preset + "\"\n";
    if (c.alpha) text += "[particles]\nalpha = " + format_float(*c.alpha) + "\n";
    const Manifest parsed = parse_manifest(text, c.preset + ".toml");
    for (const auto& row : key_rules(parsed.particles.alpha)) {
      if (c.alpha && row.info.key == "particles.alpha") continue;  // the manifest sets it
      INFO(c.preset << " at alpha " << parsed.particles.alpha << ": " << row.info.key);
      const auto& col = *std::find_if(row.presets.begin(), row.presets.end(),
                                      [&](const PresetColumn& p) { return p.preset == c.preset; });
      CHECK(get_value(parsed, row.info.key) == (col.value ? *col.value : row.default_value));
    }
  }
}

TEST_CASE("the paper preset's box length follows alpha in the reference", "[keys]") {
  CHECK(preset_value("paper", "geometry.length", 2.0) == std::optional<Value>(50.0));
  CHECK(preset_value("paper", "geometry.length", 8.0) == std::optional<Value>(100.0));
  CHECK_FALSE(preset_value("paper", "particles.seed", 2.0).has_value());
  CHECK_THROWS_AS(preset_value("nope", "run.dt", 2.0), std::invalid_argument);
}

TEST_CASE("the reference text lists every key once with its fork rule", "[keys]") {
  const std::string text = key_reference_text(8.0);
  CHECK_THAT(text, Contains("paper (alpha 8)"));
  std::istringstream in(text);
  std::string line;
  std::set<std::string> listed;
  while (std::getline(in, line)) {
    const std::string first = line.substr(0, line.find(' '));
    if (find_key(first)) {
      CHECK(listed.insert(first).second);
      const KeyInfo& info = *find_key(first);
      CHECK_THAT(line, Contains(std::string(info.expected)));
      CHECK_THAT(line, Contains(fork_column(info.fork)));
    }
  }
  CHECK(listed.size() == manifest_keys().size());
  // run.dt: 5e-05 by default, the paper's 5e-05, demo and tiny 0.00015, forkable to smaller.
  std::istringstream again(text);
  while (std::getline(again, line))
    if (line.rfind("run.dt ", 0) == 0) {
      CHECK_THAT(line, Contains("5e-05"));
      CHECK_THAT(line, Contains("0.00015"));
      CHECK_THAT(line, Contains("smaller (clock)"));
    }
}

TEST_CASE("the forkable keys are named from the key table, whole sections as section.*",
          "[keys]") {
  CHECK(forkable_keys_text() ==
        "contact.*, output.*, run.angle_deg, run.checkpoint_every, run.dt, run.duration");
}
