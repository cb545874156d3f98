// Canonical form and run id: what changes the id, what does not, and the round trip.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "provenance/manifest/build_info.hpp"
#include "provenance/manifest/canonical.hpp"
#include "provenance/manifest/keys.hpp"
#include "provenance/manifest/manifest.hpp"

using namespace chute::provenance;
using Catch::Matchers::Contains;

namespace {

BuildInfo fixed_code() {
  BuildInfo b;
  b.commit = "0123456789abcdef0123456789abcdef01234567";
  b.dirty = false;
  b.engine_version = "0.1.0";
  b.compiler = "GNU 12.2.0";
  b.flags = "-O3 -DNDEBUG -ffp-contract=off -fno-fast-math";
  b.capnp_version = "0.9.2";
  b.hdf5_version = "1.10.8";
  b.zstd_version = "1.5.4";
  return b;
}

std::string id_of(const std::string& toml) {
  return manifest_run_id(parse_manifest(toml, "m.toml"), fixed_code());
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

// A different value for `key` that the manifest still accepts.
Manifest perturbed(const Manifest& m, const KeyInfo& k) {
  const Value v = get_value(m, k.key);
  std::vector<Value> candidates;
  if (auto* d = std::get_if<double>(&v)) {
    candidates = {*d * 1.01, *d * 0.99, *d + 0.5, *d / 2};
  } else if (auto* i = std::get_if<std::uint64_t>(&v)) {
    candidates = {*i + 1};
  } else if (auto* s = std::get_if<std::string>(&v)) {
    // a format, layout or summation name, a type list or a path/hash: one of these is
    // valid for each string key
    candidates = {std::string(*s == "dump" ? "xyz" : "dump"),
                  std::string(*s == "mixed" ? "stacked" : "mixed"),
                  *s + (s->empty() ? "9" : ",9"),
                  *s + "x",
                  std::string(64, 'a'),
                  std::string("1"),
                  std::string("2"),
                  std::string(*s == "square" ? "hexagonal" : "square"),
                  std::string(*s == "exact" ? "id-order" : "exact")};
  } else {
    candidates = {!std::get<bool>(v)};
  }
  for (const auto& c : candidates) {
    Manifest out = m;
    if (c == v || !set_value(out, k.key, c).empty()) continue;
    try {
      validate_manifest(out, "perturbed");
      return out;
    } catch (const ManifestError&) {
    }
  }
  FAIL("no valid perturbation of " << k.key);
  return m;
}

}  // namespace

TEST_CASE("the canonical text lists every key once, sorted, floats as bits", "[canonical]") {
  const Manifest m;
  const std::string text = canonical_text(m, fixed_code());
  const auto lines = lines_of(text);
  // Keys added after runs were published are written only when set (keys.hpp).
  std::size_t always = 0;
  for (const auto& k : manifest_keys()) always += k.canonical_when_set ? 0 : 1;
  REQUIRE(lines.size() == 1 + always + 1 + 8);
  CHECK(lines.front() == "chute canonical manifest v1");
  CHECK(text.back() == '\n');

  std::vector<std::string> keys;
  for (std::size_t i = 1; i <= always; ++i)
    keys.push_back(lines[i].substr(0, lines[i].find(" = ")));
  CHECK(std::is_sorted(keys.begin(), keys.end()));
  CHECK(std::set<std::string>(keys.begin(), keys.end()).size() == keys.size());
  // 35 parameters always written (29 + the [initial] layout and LAMMPS-data keys), and the
  // base's diameter and layout and output.summation when set: a new Manifest field must be
  // added to the key registry too, written only when set if published records lack it.
  CHECK(keys.size() == 35);
  CHECK(manifest_keys().size() == 38);

  CHECK_THAT(text, Contains("\nrun.dt = f64:0x3f0a36e2eb1c432d\n"));  // 5e-5
  CHECK_THAT(text, Contains("\nparticles.seed = 1\n"));
  CHECK_THAT(text, Contains("\noutput.snapshot_format = \"dump\"\n"));
  CHECK_THAT(text, Contains("\noutput.snapshot_compress = false\n"));
  CHECK_THAT(text, Contains("\n[code]\ncapnp_version = \"0.9.2\"\ncommit = \""));
  CHECK_THAT(text, Contains("\ndirty = false\n"));
  CHECK_THAT(text, !Contains("preset"));
}

TEST_CASE("the run id is the SHA-256 of the canonical bytes", "[canonical]") {
  CHECK(run_id("abc") == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  const Manifest m;
  CHECK(manifest_run_id(m, fixed_code()) == run_id(canonical_text(m, fixed_code())));
  CHECK(std::regex_match(manifest_run_id(m), std::regex("[0-9a-f]{64}")));
}

TEST_CASE("key order, comments and whitespace do not change the id", "[canonical]") {
  const std::string a =
      "[particles]\nalpha = 4.0\nseed = 3\n[run]\ndt = 5e-5\nangle_deg = 23.0\n"
      "[geometry]\nlength = 30.0\nwidth = 12.0\n";
  const std::string b =
      "# the same run, written differently\n\n"
      "[geometry]\n  width=12.0   # span\n\tlength = 3.0e1\n"
      "[run]\nangle_deg = 23.0\n\n\ndt = 0.00005\n"
      "[particles]\nseed = 3  \nalpha = 4.0\n";
  const std::string c =  // dotted keys instead of tables
      "particles.seed = 3\nparticles.alpha = 4\nrun.angle_deg = 23\nrun.dt = 5.0e-5\n"
      "geometry.width = 12\ngeometry.length = 30\n";
  CHECK(id_of(a) == id_of(b));
  CHECK(id_of(a) == id_of(c));
}

TEST_CASE("an integer literal for a float key gives the same id", "[canonical]") {
  CHECK(id_of("[geometry]\nlength = 12\n") == id_of("[geometry]\nlength = 12.0\n"));
  CHECK(id_of("[run]\nduration = 0\n") == id_of("[run]\nduration = 0.0\n"));
  // -0.0 is stored as +0.0: the two spellings of zero are one run.
  CHECK(id_of("[run]\nduration = -0.0\n") == id_of("[run]\nduration = 0.0\n"));
}

TEST_CASE("changing any key changes the id", "[canonical]") {
  const Manifest base = parse_manifest("preset = \"tiny\"\n", "tiny.toml");
  const std::string base_text = canonical_text(base, fixed_code());
  const std::string base_id = run_id(base_text);
  std::set<std::string> ids{base_id};
  for (const auto& k : manifest_keys()) {
    INFO(k.key);
    const Manifest p = perturbed(base, k);
    const std::string text = canonical_text(p, fixed_code());
    CHECK(run_id(text) != base_id);
    ids.insert(run_id(text));
    // Exactly that key's line differs (or, for a key written only when set, is added).
    const auto a = lines_of(base_text), b = lines_of(text);
    if (k.canonical_when_set) {
      REQUIRE(b.size() == a.size() + 1);
      std::size_t added = 0;
      for (const auto& line : b) added += line.rfind(std::string(k.key) + " = ", 0) == 0;
      CHECK(added == 1);
      continue;
    }
    REQUIRE(a.size() == b.size());
    int differing = 0;
    for (std::size_t i = 0; i < a.size(); ++i)
      if (a[i] != b[i]) {
        ++differing;
        CHECK(b[i].rfind(std::string(k.key) + " = ", 0) == 0);
      }
    CHECK(differing == 1);
  }
  CHECK(ids.size() == manifest_keys().size() + 1);
  // The smallest float change still counts: one ulp of dt.
  Manifest ulp = base;
  ulp.run.dt = std::nextafter(base.run.dt, 1.0);
  CHECK(manifest_run_id(ulp, fixed_code()) != base_id);
}

TEST_CASE("the code part changes the id", "[canonical]") {
  const Manifest m;
  const std::string base = manifest_run_id(m, fixed_code());
  BuildInfo c = fixed_code();
  c.commit[0] = 'f';
  CHECK(manifest_run_id(m, c) != base);
  c = fixed_code();
  c.dirty = true;
  CHECK(manifest_run_id(m, c) != base);
  c = fixed_code();
  c.flags += " -march=native";
  CHECK(manifest_run_id(m, c) != base);
  c = fixed_code();
  c.zstd_version = "1.5.5";
  CHECK(manifest_run_id(m, c) != base);
  CHECK(parameters_text(m) == parameters_text(m));
  CHECK_THAT(canonical_text(m, c), Contains(code_text(c)));
}

TEST_CASE("the preset name does not change the id, its values do", "[canonical]") {
  const Manifest with = parse_manifest("preset = \"demo\"\n", "with.toml");
  // The same values spelled out, with no preset: describe() minus its preset line.
  std::string spelled = describe(with);
  spelled.erase(spelled.find("preset = "),
                spelled.find('\n', spelled.find("preset = ")) - spelled.find("preset = ") + 1);
  const Manifest without = parse_manifest(spelled, "without.toml");
  CHECK(without.preset.empty());
  CHECK(manifest_run_id(with, fixed_code()) == manifest_run_id(without, fixed_code()));
  CHECK(id_of("preset = \"demo\"\n") != id_of("preset = \"tiny\"\n"));
}

TEST_CASE("a canonical text parses back to the same manifest and code", "[canonical]") {
  Manifest m = parse_manifest(
      "preset = \"paper\"\n[particles]\nalpha = 6\ncoarse_mass_fraction = 0.7\n"
      "seed = 9223372036854775807\n[output]\nsnapshot_format = \"xyz\"\n",
      "paper.toml");
  BuildInfo code = fixed_code();
  code.dirty = true;
  code.flags = "-O2 -DNAME=\"quoted\\\\path\"";  // quotes and backslashes survive
  const std::string text = canonical_text(m, code);
  const CanonicalRecord rec = parse_canonical(text, "record.txt");
  CHECK(canonical_text(rec.manifest, rec.code) == text);
  CHECK(rec.manifest.preset.empty());
  CHECK(rec.manifest.particles.seed == 9223372036854775807ULL);
  CHECK(rec.manifest.particles.alpha == 6.0);
  CHECK(rec.manifest.output.snapshot_format == "xyz");
  CHECK(rec.code.flags == code.flags);
  CHECK(rec.code.dirty);
  CHECK(rec.code.commit == code.commit);
  // And with this binary's own build info.
  const std::string mine = canonical_text(m, build_info());
  CHECK(canonical_text(parse_canonical(mine, "mine").manifest, build_info()) == mine);
}

TEST_CASE("parse_canonical accepts only exact canonical bytes", "[canonical]") {
  const std::string good = canonical_text(Manifest{}, fixed_code());
  auto replace = [&](const std::string& from, const std::string& to) {
    std::string t = good;
    const auto p = t.find(from);
    REQUIRE(p != std::string::npos);
    return t.replace(p, from.size(), to);
  };
  auto error_of = [](const std::string& text) -> std::string {
    try {
      parse_canonical(text, "rec.txt");
    } catch (const ManifestError& e) {
      return e.what();
    }
    FAIL("accepted:\n" << text);
    return {};
  };
  CHECK_THAT(error_of(replace("run.dt = f64:0x3f0a36e2eb1c432d", "run.dt = 5e-05")),
             Contains("rec.txt:") && Contains("run.dt"));
  CHECK_THAT(error_of(replace("f64:0x3f0a36e2eb1c432d", "f64:0x3F0A36E2EB1C432D")),
             Contains("does not re-encode"));
  CHECK_THAT(error_of(replace("particles.seed = 1", "particles.seed = 01")),
             Contains("does not re-encode"));
  CHECK_THAT(error_of(replace("run.dt = ", "run.dtt = ")), Contains("expected \"run.dt = ...\""));
  CHECK_THAT(error_of(replace("chute canonical manifest v1", "chute canonical manifest v2")),
             Contains("rec.txt:1:"));
  CHECK_THAT(error_of(good + "extra = 1\n"), Contains("after the [code] part"));
  CHECK_THAT(error_of(good.substr(0, good.size() - 1)), Contains("no newline"));
  CHECK_THAT(error_of(good.substr(0, good.find("[code]"))), Contains("got the end"));
  // Values are validated as in a manifest: dt above the stability limit is refused.
  CHECK_THAT(error_of(replace("f64:0x3f0a36e2eb1c432d", "f64:0x3f50624dd2f1a9fc")),  // 1e-3
             Contains("exceeds the stability limit"));
  CHECK_THAT(
      error_of(replace("output.snapshot_format = \"dump\"", "output.snapshot_format = \"png\"")),
      Contains("output.snapshot_format"));
}

TEST_CASE("the build info describes this binary", "[canonical]") {
  const BuildInfo& b = build_info();
  CHECK(&b == &build_info());
  CHECK((b.commit == "unknown" || std::regex_match(b.commit, std::regex("[0-9a-f]{40}"))));
  if (b.commit == "unknown") CHECK(b.dirty);
  CHECK_FALSE(b.engine_version.empty());
  CHECK_FALSE(b.compiler.empty());
  CHECK_THAT(b.flags, Contains("-ffp-contract=off"));
  const std::regex version("[0-9]+\\.[0-9]+\\.[0-9]+");
  CHECK(std::regex_match(b.capnp_version, version));
  CHECK(std::regex_match(b.hdf5_version, version));
  CHECK(std::regex_match(b.zstd_version, version));
  // the label a log's advanced records carry
  BuildInfo clean = b;
  clean.commit = "7f4005f08ad00b8335e46bc6dddb5eb3ba5708fc";
  clean.dirty = false;
  CHECK(build_label(clean) == "7f4005f08ad0");
  clean.dirty = true;
  CHECK(build_label(clean) == "7f4005f08ad0-dirty");
  clean.commit = "unknown";
  CHECK(build_label(clean) == "unknown-dirty");
}

TEST_CASE("a key written only when set: absent it is its default, present it round-trips, "
          "and its default spelled out is refused",
          "[canonical]") {
  const Manifest plain = parse_manifest("preset = \"tiny\"\n", "tiny.toml");
  const std::string text = canonical_text(plain, fixed_code());
  CHECK_THAT(text, !Contains("base_layout") && !Contains("base_diameter"));
  CHECK(parse_canonical(text, "plain").manifest.geometry.base_layout == "jittered");
  const Manifest square = parse_manifest(
      "preset = \"tiny\"\n[geometry]\nbase_layout = \"square\"\nbase_diameter = 1.5\n", "sq.toml");
  const std::string sq = canonical_text(square, fixed_code());
  CHECK_THAT(sq, Contains("\ngeometry.base_diameter = f64:0x3ff8000000000000\n"
                          "geometry.base_layout = \"square\"\ngeometry.length = "));
  const CanonicalRecord back = parse_canonical(sq, "square");
  CHECK(back.manifest.geometry.base_layout == "square");
  CHECK(back.manifest.geometry.base_diameter == 1.5);
  // The default written out would be a second text for the same run: refused.
  std::string spelled = text;
  spelled.insert(spelled.find("geometry.length = "), "geometry.base_layout = \"jittered\"\n");
  CHECK_THROWS(parse_canonical(spelled, "spelled"));
}

TEST_CASE("output.summation is written only when exact: earlier runs keep their ids",
          "[canonical]") {
  const Manifest plain = parse_manifest("preset = \"tiny\"\n", "tiny.toml");
  const Manifest exact =
      parse_manifest("preset = \"tiny\"\n[output]\nsummation = \"exact\"\n", "exact.toml");
  CHECK_THAT(canonical_text(plain, fixed_code()), !Contains("summation"));
  const std::string text = canonical_text(exact, fixed_code());
  CHECK_THAT(text, Contains("\noutput.summation = \"exact\"\n"));
  CHECK(parse_canonical(text, "exact").manifest.output.summation == "exact");
  CHECK(manifest_run_id(plain, fixed_code()) != manifest_run_id(exact, fixed_code()));
  CHECK_THROWS_WITH(
      parse_manifest("preset = \"tiny\"\n[output]\nsummation = \"kahan\"\n", "bad.toml"),
      Contains("bad.toml") && Contains("output.summation") && Contains("\"id-order\", \"exact\""));
}
