// The [fork] part of the canonical form: round trip, what it changes in the id, and the
// texts parse_canonical refuses.
#include <catch2/catch.hpp>
#include <string>

#include "provenance/manifest/canonical.hpp"
#include "provenance/manifest/keys.hpp"
#include "provenance/manifest/manifest.hpp"

using namespace chute::provenance;
using Catch::Matchers::Contains;

namespace {

BuildInfo code() {
  BuildInfo b;
  b.commit = "0123456789abcdef0123456789abcdef01234567";
  b.dirty = false;
  b.engine_version = "0.1.0";
  b.compiler = "GNU 12.2.0";
  b.flags = "-O3";
  b.capnp_version = "0.9.2";
  b.hdf5_version = "1.10.8";
  b.zstd_version = "1.5.4";
  return b;
}

struct Forked {
  Manifest manifest;
  ForkOrigin origin;
};

Forked friction_fork() {
  Forked f;
  f.manifest = with_overrides(parse_manifest("preset = \"tiny\"\n", "m.toml"),
                              {"contact.friction=0.3", "run.duration=2"});
  f.origin.parent_run = std::string(64, 'a');
  f.origin.parent_step = 36666;
  f.origin.parent_checkpoint = std::string(64, 'b');
  f.origin.changes = {{"contact.friction", Value(0.3)}, {"run.duration", Value(2.0)}};
  return f;
}

}  // namespace

TEST_CASE("a forked run's canonical text appends [fork] and round-trips", "[canonical][fork]") {
  const Forked f = friction_fork();
  const std::string plain = canonical_text(f.manifest, code());
  const std::string text = canonical_text(f.manifest, code(), f.origin);
  // Runs that are not forks keep the text (and id) they had before forks existed.
  REQUIRE(text.starts_with(plain));
  REQUIRE(text.substr(plain.size()) ==
          "[fork]\nparent_checkpoint = \"" + std::string(64, 'b') + "\"\nparent_run = \"" +
              std::string(64, 'a') +
              "\"\nparent_step = 36666\n[fork.set]\ncontact.friction = f64:0x3fd3333333333333\n"
              "run.duration = f64:0x4000000000000000\n");
  REQUIRE(run_id(text) != run_id(plain));

  const CanonicalRecord back = parse_canonical(text, "fork");
  REQUIRE(back.fork);
  REQUIRE(*back.fork == f.origin);
  REQUIRE(canonical_text(back.manifest, back.code, *back.fork) == text);
  REQUIRE_FALSE(parse_canonical(plain, "plain").fork);

  // Another parent step or checkpoint is another run.
  ForkOrigin later = f.origin;
  later.parent_step += 1;
  REQUIRE(run_id(canonical_text(f.manifest, code(), later)) != run_id(text));
}

TEST_CASE("parse_canonical refuses a [fork] part that does not match its manifest",
          "[canonical][fork]") {
  const Forked f = friction_fork();
  const std::string text = canonical_text(f.manifest, code(), f.origin);
  auto replaced = [&](const std::string& from, const std::string& to) {
    std::string t = text;
    const auto at = t.find(from);
    REQUIRE(at != std::string::npos);
    return t.replace(at, from.size(), to);
  };
  // A change whose value is not the manifest's.
  REQUIRE_THROWS_WITH(parse_canonical(replaced("contact.friction = f64:0x3fd3333333333333",
                                               "contact.friction = f64:0x3fe0000000000000"),
                                      "x"),
                      Contains("differs from the manifest's value"));
  // Keys out of order.
  ForkOrigin unsorted = f.origin;
  std::swap(unsorted.changes[0], unsorted.changes[1]);
  REQUIRE_THROWS_WITH(parse_canonical(canonical_text(f.manifest, code(), unsorted), "x"),
                      Contains("not strictly sorted"));
  REQUIRE_THROWS_WITH(parse_canonical(replaced("[fork.set]\n", "[fork.set]\nbogus.key = 1\n"), "x"),
                      Contains("unknown key bogus.key"));
  REQUIRE_THROWS_WITH(parse_canonical(replaced("parent_step = 36666", "parent_step = -1"), "x"),
                      Contains("parent_step"));
  REQUIRE_THROWS_WITH(parse_canonical(text + "extra\n", "x"), Contains("x:"));
  REQUIRE_THROWS_WITH(parse_canonical(replaced("[fork]\n", "[frok]\n"), "x"),
                      Contains("expected \"[fork]\""));
}

TEST_CASE("a fork to a smaller dt records its renumbered start step, and only such a fork does",
          "[canonical][fork]") {
  Forked f = friction_fork();
  const std::string without = canonical_text(f.manifest, code(), f.origin);
  REQUIRE_THAT(without, !Contains("start_step"));  // forks that keep dt: texts unchanged
  f.manifest = with_overrides(f.manifest, {"run.dt=5e-5"});
  f.origin.changes.insert(f.origin.changes.begin() + 1, {"run.dt", Value(5e-5)});  // sorted
  f.origin.start_step = 36666 + 2 * 30000;
  const std::string text = canonical_text(f.manifest, code(), f.origin);
  REQUIRE_THAT(text, Contains("parent_step = 36666\nstart_step = 96666\n[fork.set]\n"));
  const CanonicalRecord back = parse_canonical(text, "fork");
  REQUIRE(back.fork == f.origin);
  REQUIRE(back.fork->child_start_step() == 96666);
  REQUIRE(run_id(text) != run_id(canonical_text(f.manifest, code(), ForkOrigin{
                                                   f.origin.parent_run, f.origin.parent_step,
                                                   f.origin.parent_checkpoint, f.origin.changes,
                                                   std::nullopt, std::nullopt})));
  // A start step at or below the parent's is not a renumbering to a smaller dt.
  std::string bad = text;
  bad.replace(bad.find("start_step = 96666"), 18, "start_step = 36666");
  REQUIRE_THROWS_WITH(parse_canonical(bad, "fork"), Contains("start_step"));
}

TEST_CASE("an ensemble member's perturbation is in its canonical [fork] part and round-trips",
          "[canonical][fork]") {
  Forked f = friction_fork();
  f.origin.perturbation = ForkOrigin::Perturbation{1e-6, 3};
  const std::string text = canonical_text(f.manifest, code(), f.origin);
  REQUIRE_THAT(text, Contains("parent_step = 36666\nperturbation = f64:0x3eb0c6f7a0b5ed8d\n"
                              "perturbation_member = 3\n[fork.set]\n"));
  const CanonicalRecord back = parse_canonical(text, "member");
  REQUIRE(back.fork == f.origin);
  Forked plain = friction_fork();
  CHECK(run_id(text) != run_id(canonical_text(plain.manifest, code(), plain.origin)));
  std::string zero = text;
  zero.replace(zero.find("perturbation_member = 3"), 23, "perturbation_member = 0");
  REQUIRE_THROWS_WITH(parse_canonical(zero, "member"), Contains("perturbation_member"));
}
