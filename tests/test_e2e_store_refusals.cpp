// End-to-end: bad input and damaged stores are refused with an error naming the file, and
// the store is left exactly as it was.
#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "storage/object_store.hpp"
#include "support/e2e_store_fixture.hpp"

using namespace chute;
using namespace chute::test::e2e_store;
using Catch::Matchers::Contains;
using chute::test::ScratchDir;
namespace fs = std::filesystem;

TEST_CASE(
    "e2e: a bad manifest is refused, naming the file and the key, and the store is "
    "left untouched",
    "[e2e]") {
  struct Case {
    const char* name;
    const char* text;
    std::vector<std::string> expected;  // in stderr
  };
  const std::vector<Case> cases = {
      {"bad_toml.toml", "preset = \"tiny\"\n[run\nduration = 0.6\n", {"bad_toml.toml:2:", "TOML"}},
      {"unknown_key.toml",
       "preset = \"tiny\"\n[run]\ndurashun = 0.6\n",
       {"unknown_key.toml:3:", "run.durashun"}},
      {"wrong_type.toml",
       "preset = \"tiny\"\n[run]\nduration = \"long\"\n",
       {"wrong_type.toml:3:", "run.duration", "float"}},
      {"dt_too_large.toml",
       "preset = \"tiny\"\n[run]\ndt = 0.01\n",
       {"dt_too_large.toml", "run.dt", "stability"}},
  };
  const StoredRun& ref = reference("e2e_flow.toml");
  ScratchDir dir;
  const fs::path existing = dir.path() / "existing";
  copy_store(ref.store, existing);
  const auto before = test::snapshot_directory(existing);
  REQUIRE(before);
  for (const auto& c : cases) {
    const fs::path file = dir.path() / c.name;
    write_bytes(file, c.text);
    for (const fs::path& store : {dir.path() / "absent", existing}) {
      INFO(c.name << " with store " << store);
      const auto r = run_chute({"run", file.string(), "--store", store.string()});
      INFO(r.describe());
      REQUIRE(r.exit_code != 0);
      REQUIRE_FALSE(r.killed);
      for (const auto& e : c.expected) REQUIRE_THAT(r.err, Contains(e));
      REQUIRE_THAT(r.out, !Contains("digest"));
      if (store == existing) {
        REQUIRE(test::snapshot_directory(existing) == before);
      } else {
        REQUIRE_FALSE(fs::exists(store));
      }
    }
  }
}

TEST_CASE(
    "e2e: `chute run` of a manifest whose run exists refuses, points to resume, and "
    "leaves the store untouched",
    "[e2e]") {
  const StoredRun& finished = reference("e2e_flow.toml");
  const StoredRun& stopped = stopped_flow_run();
  for (const StoredRun* run : {&finished, &stopped}) {
    INFO((run->status.finished ? "finished run" : "stopped run"));
    ScratchDir dir;
    const fs::path s = dir.path() / "s";
    copy_store(run->store, s);
    const auto before = test::snapshot_directory(s);
    const auto r = run_chute({"run", manifest("e2e_flow.toml").string(), "--store", s.string()});
    INFO(r.describe());
    REQUIRE(r.exit_code != 0);
    REQUIRE_THAT(r.err, Contains("already exists"));
    REQUIRE_THAT(r.err, Contains("chute resume " + run->id.substr(0, 12)));
    REQUIRE(test::snapshot_directory(s) == before);
  }
}

TEST_CASE(
    "e2e: damaged objects and event logs are reported naming the file, and the store "
    "is left as it was",
    "[e2e]") {
  const StoredRun& stopped = stopped_flow_run();
  const StoredRun& ref = reference("e2e_flow.toml");
  const std::string& id = stopped.id;
  REQUIRE(stopped.status.checkpoints.size() == 4);
  ScratchDir dir;
  const fs::path s = dir.path() / "s";
  copy_store(stopped.store, s);
  const storage::RunStore store(s);
  const fs::path latest = store.objects().path_of(stopped.status.latest_checkpoint->address);
  const fs::path events = store.events_path(id);
  const auto& first_checkpoint = stopped.status.checkpoints.front();
  const std::string at_first = id + "@" + std::to_string(first_checkpoint.step);

  // Each of these must fail, name `file` on stderr, and change nothing (but the lock's pid).
  auto require_refused = [&](const std::vector<std::string>& verbs, const fs::path& file) {
    for (const auto& verb : verbs) {
      INFO("chute " << verb);
      const auto before = test::snapshot_directory(s, is_lock_file);
      const auto r = run_chute({verb, id, "--store", s.string()});
      INFO(r.describe());
      REQUIRE(r.exit_code != 0);
      REQUIRE_THAT(r.err, Contains(file.string()));
      REQUIRE(test::snapshot_directory(s, is_lock_file) == before);
    }
  };

  // resume does not refuse a damaged latest checkpoint (issue 10): it names it and goes on
  // from the latest intact one, to the same digest and profiles.
  auto require_resume_falls_back = [&](const fs::path& file) {
    const auto r = run_chute({"resume", id, "--store", s.string()});
    INFO(r.describe());
    REQUIRE(r.exit_code == 0);
    REQUIRE_THAT(r.err, Contains(file.string()) && Contains("trying an earlier one"));
    REQUIRE(printed_digest(r) == ref.digest);
    REQUIRE(byte_difference(read_bytes(store.profiles_path(id)), ref.profiles) == "");
  };

  SECTION("a truncated checkpoint object") {
    const std::string bytes = read_bytes(latest);
    test::overwrite_file(latest, bytes.substr(0, bytes.size() / 2));
    require_refused({"digest"}, latest);
    require_resume_falls_back(latest);
    // Checkpoints in other objects still read.
    const auto r = run_chute({"digest", at_first, "--store", s.string()});
    INFO(r.describe());
    REQUIRE(r.exit_code == 0);
    REQUIRE_THAT(r.out, Contains("digest " + first_checkpoint.digest));
  }

  SECTION("one flipped byte in a checkpoint object") {
    std::string bytes = read_bytes(latest);
    bytes[bytes.size() / 2] = static_cast<char>(bytes[bytes.size() / 2] ^ 0x10);
    test::overwrite_file(latest, bytes);
    require_refused({"digest"}, latest);
    require_resume_falls_back(latest);
  }

  SECTION("a truncated profiles.h5 behind a checkpoint is kept aside and recomputed") {
    // Not what a kill leaves (the file only grows), but what a full disk or a careless copy
    // can. The samples are a function of the checkpoints: resume re-runs from the first
    // one, checks the digests the log recorded on the way, and writes the same bytes.
    const fs::path profiles = store.profiles_path(id);
    const std::string bytes = read_bytes(profiles);
    const std::string damaged = bytes.substr(0, bytes.size() / 2);
    write_bytes(profiles, damaged);
    const auto r = run_chute({"resume", id, "--store", s.string()});
    INFO(r.describe());
    REQUIRE(r.exit_code == 0);
    CHECK_THAT(r.err, Contains(profiles.string()) && Contains("recomputing"));
    CHECK(printed_digest(r) == ref.digest);
    CHECK(byte_difference(read_bytes(profiles), ref.profiles) == "");
    fs::path aside = profiles;
    aside += ".damaged";
    CHECK(read_bytes(aside) == damaged);  // what the user had is never deleted
    CHECK(store.status(id).conflicting_steps.empty());
  }

  SECTION("a record in the middle of events.log that fails its CRC") {
    std::string log = read_bytes(events);
    const auto frames = frame_starts(log);
    const std::size_t byte = frames[3] + storage::kFrameHeaderBytes + 5;  // in record 3's payload
    log[byte] = static_cast<char>(log[byte] ^ 0x01);
    write_bytes(events, log);
    require_refused({"log", "digest", "resume"}, events);
    const auto r = run_chute({"log", id, "--store", s.string()});
    REQUIRE_THAT(r.err, Contains("record 3"));
  }

  SECTION("a torn final record: `log` and `digest` report it and work; `resume` drops it") {
    const std::string log = read_bytes(events);
    const auto frames = frame_starts(log);
    // The first half of a copy of the last record, as a kill in the middle of its write
    // would leave it.
    const std::string record = log.substr(frames.back());
    write_bytes(events, log + record.substr(0, record.size() / 2));
    const auto before = test::snapshot_directory(s);

    const auto l = run_chute({"log", id, "--store", s.string()});
    INFO(l.describe());
    REQUIRE(l.exit_code == 0);
    REQUIRE_THAT(l.err, Contains(events.string()));
    REQUIRE_THAT(l.err, Contains("torn"));
    for (std::size_t k = 0; k < frames.size(); ++k)
      REQUIRE_THAT(l.out, Contains("#" + std::to_string(k) + "  "));
    REQUIRE_THAT(l.out, !Contains("#" + std::to_string(frames.size()) + "  "));
    const auto d = run_chute({"digest", id, "--store", s.string()});
    INFO(d.describe());
    REQUIRE(d.exit_code == 0);
    REQUIRE_THAT(d.out, Contains("digest " + stopped.digest));
    REQUIRE(test::snapshot_directory(s) == before);

    const auto r = run_chute({"resume", id, "--store", s.string()});
    INFO(r.describe());
    REQUIRE(r.exit_code == 0);
    REQUIRE_THAT(r.err, Contains("torn"));
    REQUIRE(printed_digest(r) == ref.digest);
    require_same_finished_run(s, ref);
    const auto after = run_chute({"log", id, "--store", s.string()});
    REQUIRE(after.exit_code == 0);
    REQUIRE_THAT(after.err, !Contains("torn"));
  }
}
