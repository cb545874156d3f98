// End-to-end: the members of a predictability ensemble (issue 27, item 4), exact forks of
// one checkpoint. Member 0 (a fork that changes nothing) reproduces its parent's bits at
// every recorded step; member K carries a velocity perturbation of relative size EPS keyed
// by K and each particle id, recorded in its canonical manifest: it differs from the parent
// and from another member, reproduces by its hash, comes out the same when forked twice,
// resumes and replays through its start with the same bits.
#include <catch2/catch.hpp>

#include <map>
#include <string>
#include <vector>

#include "provenance/manifest/canonical.hpp"
#include "storage/run_store.hpp"
#include "support/workflows_fixture.hpp"

using namespace chute;
using namespace chute::test::workflows;
using Catch::Matchers::Contains;
using chute::test::CommandResult;
using chute::test::ScratchDir;
namespace fs = std::filesystem;

namespace {

std::vector<std::string> member(const Parent& p, const fs::path& store, int k) {
  std::vector<std::string> a = {"fork", p.id + "@" + std::to_string(p.status.checkpoints[1].step),
                                "--store", store.string()};
  if (k > 0) a.insert(a.end(), {"--perturb", "1e-6", "--member", std::to_string(k)});
  return a;
}

std::map<std::uint64_t, std::string> digests(const fs::path& store, const std::string& id) {
  std::map<std::uint64_t, std::string> out;
  for (const auto& d : storage::RunStore(store).status(id).digests) out.emplace(d.step, d.digest);
  return out;
}

}  // namespace

TEST_CASE("ensemble members: member 0 is its parent's bits, member K a recorded perturbation",
          "[workflows][fork][ensemble]") {
  const Parent& p = parent();
  ScratchDir dir;
  const fs::path store = dir.path() / "store";
  copy_store(p.store, store);
  const std::string m0 = word_after(chute_ok(member(p, store, 0)), "run");
  const std::string m1 = word_after(chute_ok(member(p, store, 1)), "run");
  const std::string m2 = word_after(chute_ok(member(p, store, 2)), "run");

  const auto parent_digests = digests(p.store, p.id);
  const auto d0 = digests(store, m0), d1 = digests(store, m1), d2 = digests(store, m2);
  std::size_t common = 0, differ = 0;
  for (const auto& [step, digest] : d0)
    if (parent_digests.count(step)) {
      ++common;
      CHECK(digest == parent_digests.at(step));  // member 0: the parent's bits
    }
  CHECK(common >= 5);
  for (const auto& [step, digest] : d1) {
    if (step <= p.status.checkpoints[1].step) continue;  // its start is the parent's state
    ++differ;
    CHECK(digest != parent_digests.at(step));
    CHECK(digest != d2.at(step));
  }
  CHECK(differ >= 4);

  // The perturbation is in the member's canonical manifest, so its id says it.
  const auto rec = provenance::parse_canonical(storage::RunStore(store).status(m1).manifest, "m1");
  REQUIRE(rec.fork->perturbation);
  CHECK(rec.fork->perturbation->member == 1);
  CHECK(rec.fork->perturbation->eps == 1e-6);

  // It reproduces by its hash; the same member forked again elsewhere is the same run.
  CHECK_THAT(chute_ok({"reproduce", m1, "--store", store.string()}).out, Contains("identical at all"));
  const fs::path again = dir.path() / "again";
  copy_store(p.store, again);
  CHECK(word_after(chute_ok(member(p, again, 1)), "run") == m1);
  CHECK(digests(again, m1) == d1);

  // Stopped 50 steps after its start and resumed: the same bits at every step the
  // uninterrupted member recorded (the stop adds its own checkpoint).
  const fs::path stopped = dir.path() / "stopped";
  copy_store(p.store, stopped);
  std::vector<std::string> a = member(p, stopped, 1);
  a.insert(a.end(), {"--steps", "50"});
  chute_ok(a);
  chute_ok({"resume", m1, "--store", stopped.string()});
  const auto resumed = digests(stopped, m1);
  for (const auto& [step, digest] : d1) CHECK(resumed.at(step) == digest);

  // A replay from its start (the parent's state, perturbed as it begins) passes the
  // digests the member recorded after it.
  const double t_fork = 0.09;
  chute_ok({"replay", m1, "--from", std::to_string(t_fork), "--to", "0.27", "--store", store.string()});
}

TEST_CASE("ensemble members: --perturb and --member go together, and EPS is a small number",
          "[workflows][fork][ensemble]") {
  const Parent& p = parent();
  ScratchDir dir;
  const fs::path store = dir.path() / "store";
  copy_store(p.store, store);
  const std::string at = p.id + "@" + std::to_string(p.status.checkpoints[1].step);
  const auto alone = chute_cmd({"fork", at, "--perturb", "1e-6", "--store", store.string()});
  CHECK(alone.exit_code == 1);
  CHECK_THAT(alone.err, Contains("go together"));
  const auto big = chute_cmd({"fork", at, "--perturb", "2", "--member", "1", "--store", store.string()});
  CHECK(big.exit_code == 1);
  CHECK_THAT(big.err, Contains("expected a relative size in (0, 1)"));
}

TEST_CASE("chute ensemble: runs the members, checks member 0 against the parent, reports the "
          "divergence, and gives the same bits twice",
          "[workflows][fork][ensemble]") {
  const Parent& p = parent();
  ScratchDir dir;
  const fs::path store = dir.path() / "store";
  copy_store(p.store, store);
  const std::string at = p.id + "@" + std::to_string(p.status.checkpoints[1].step);
  const auto first = chute_ok({"ensemble", at, "--members", "3", "--perturbation", "1e-6",
                               "--jobs", "2", "--store", store.string(), "--plot", "-o",
                               (dir.path() / "e.png").string()});
  REQUIRE_THAT(first.out, Contains("member 0 reproduces its parent's bits at"));
  REQUIRE_THAT(first.err, Contains("3 members, 3 to run"));
  CHECK(fs::file_size(dir.path() / "e.png") > 1000);
  // Three members in the store besides the parent, each finished.
  const storage::RunStore s(store);
  std::vector<std::string> members;
  for (const auto& id : s.list_runs())
    if (id != p.id) members.push_back(id);
  REQUIRE(members.size() == 3);
  std::map<std::string, std::map<std::uint64_t, std::string>> before;
  for (const auto& id : members) {
    CHECK(s.status(id).finished);
    before[id] = digests(store, id);
  }
  // Again: nothing to run, the same report. In a fresh copy: the same runs, the same bits.
  const auto again = chute_ok({"ensemble", at, "--members", "3", "--store", store.string()});
  CHECK_THAT(again.err, Contains("0 to run"));
  const fs::path other = dir.path() / "other";
  copy_store(p.store, other);
  chute_ok({"ensemble", at, "--members", "3", "--store", other.string()});
  for (const auto& id : members) CHECK(digests(other, id) == before[id]);
}
