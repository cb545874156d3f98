// Run store: store root resolution, run lifecycle, writer lock, run id prefixes.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <fstream>
#include <set>
#include <string>

#include "core/sha256.hpp"
#include "storage/checkpoint.hpp"
#include "storage/errors.hpp"
#include "storage/run_store.hpp"
#include "support/scoped_env.hpp"
#include "support/storage_fixtures.hpp"

using namespace chute;
using namespace chute::storage;
using chute::test::ScratchDir;
using chute::test::ScopedEnv;
using chute::test::snapshot_tree;

namespace {


std::string id_of(const std::string& manifest) {
  return core::sha256_hex(manifest);
}

}  // namespace

TEST_CASE("the store root comes from --store, then $CHUTE_STORE, then ./chute-store",
          "[storage][run_store]") {
  {
    ScopedEnv env("CHUTE_STORE", "/from/env");
    REQUIRE(resolve_store_root(std::string("/from/flag")) == fs::path("/from/flag"));
    REQUIRE(resolve_store_root(std::nullopt) == fs::path("/from/env"));
    REQUIRE_THROWS_AS(resolve_store_root(std::string()), std::invalid_argument);
  }
  {
    ScopedEnv env("CHUTE_STORE", "");  // set but empty counts as unset
    REQUIRE(resolve_store_root(std::nullopt) == fs::path("./chute-store"));
  }
  ScopedEnv env("CHUTE_STORE", nullptr);
  REQUIRE(resolve_store_root(std::nullopt) == fs::path("./chute-store"));
}

TEST_CASE("a run is created, written, reopened and read back", "[storage][run_store]") {
  ScratchDir dir;
  RunStore store(dir.path() / "store");
  REQUIRE(store.list_runs().empty());
  REQUIRE_FALSE(fs::exists(dir.path() / "store"));  // listing creates nothing

  const std::string manifest = "[run]\nangle_deg = 22\n";
  const std::string id = id_of(manifest);
  const core::State state = chute::test::varied_state(120, 4);
  std::string address;
  {
    ActiveRun run = store.create_run(id, manifest);
    REQUIRE(run.id() == id);
    REQUIRE(run.directory() == dir.path() / "store" / "runs" / id);
    REQUIRE(run.profiles_path() == run.directory() / "profiles.h5");
    address = write_checkpoint(store.objects(), {state, state.step - 2});
    run.append(Advanced{0, state.step, std::string(64, 'e')});
    run.append(Checkpointed{state.step, std::string(64, 'e'), address});
    REQUIRE(run.status().latest_checkpoint->address == address);
    REQUIRE_THROWS_WITH(store.create_run(id, manifest), Catch::Contains(id));  // locked
  }
  REQUIRE(fs::is_regular_file(dir.path() / "store" / "runs" / id / "events.log"));
  REQUIRE(fs::is_regular_file(store.objects().path_of(address)));
  REQUIRE(store.list_runs() == std::vector<std::string>{id});
  REQUIRE(store.has_run(id));

  // Read-only access changes nothing on disk.
  const auto before = snapshot_tree(dir.path());
  const RunStatus status = store.status(id);
  REQUIRE(status.run_id == id);
  REQUIRE(status.manifest == manifest);
  REQUIRE(status.latest_checkpoint == CheckpointRef{state.step, address, std::string(64, 'e')});
  REQUIRE(store.read_events(id).events.size() == 3);
  const Checkpoint restored = read_checkpoint(store.objects(), address);
  REQUIRE(restored.state.particles.id == state.particles.id);
  REQUIRE(restored.flow_start_step == state.step - 2);
  REQUIRE(snapshot_tree(dir.path()) == before);

  // Creating it again is refused; resuming appends after the existing events.
  REQUIRE_THROWS_WITH(store.create_run(id, manifest),
                      Catch::Contains("run " + id + " already exists"));
  ActiveRun resumed = store.open_run(id);
  REQUIRE(resumed.recovery_warning().empty());
  REQUIRE(resumed.append(Finished{state.step, std::string(64, 'e')}).sequence == 3);
  REQUIRE(resumed.status().finished);
}

TEST_CASE("a creation killed midway leaves nothing for the next one, however young",
          "[storage][run_store]") {
  // A writer killed between its temporary log and the rename leaves the temporary
  // unlocked; the retry, a moment later, holds the run's lock and takes it away.
  ScratchDir dir;
  RunStore store(dir.path() / "store");
  const std::string manifest = "[run]\nangle_deg = 22\n";
  const std::string id = id_of(manifest);
  fs::create_directories(store.run_directory(id));
  const fs::path left = store.run_directory(id) / ".tmp-Ab3dEf";
  std::ofstream(left) << "a frame that never got its name";
  { ActiveRun run = store.create_run(id, manifest); }
  REQUIRE_FALSE(fs::exists(left));
  std::set<std::string> files;
  for (const auto& entry : fs::directory_iterator(store.run_directory(id)))
    files.insert(entry.path().filename().string());
  REQUIRE(files == std::set<std::string>{"events.log", "lock"});
}

TEST_CASE("only one writer holds a run", "[storage][run_store]") {
  ScratchDir dir;
  RunStore store(dir.path());
  const std::string id = id_of("m");
  std::optional<ActiveRun> first(store.create_run(id, "m"));

  // A second holder fails at once (flock locks are per open file, so this is the same
  // conflict another process would hit), naming the run and the holder.
  try {
    store.open_run(id);
    FAIL("second writer got the lock");
  } catch (const RunLockedError& e) {
    const std::string message = e.what();
    REQUIRE_THAT(message, Catch::StartsWith("run " + id + " is being written by another process"));
    REQUIRE_THAT(message, Catch::Contains("pid " + std::to_string(::getpid())));
    REQUIRE_THAT(message, Catch::Contains((dir.path() / "runs" / id / "lock").string()));
  }
  REQUIRE_THROWS_AS(store.lock_run(id), RunLockedError);

  // Readers need no lock.
  REQUIRE(store.status(id).run_id == id);

  first.reset();  // releases the lock
  ActiveRun second = store.open_run(id);
  REQUIRE(second.status().run_id == id);
}

TEST_CASE("opening a run repairs a torn log tail and reports it", "[storage][run_store]") {
  ScratchDir dir;
  RunStore store(dir.path());
  const std::string id = id_of("torn");
  store.create_run(id, "torn").append(Advanced{0, 10, std::string(64, 'a')});
  {
    std::ofstream out(store.events_path(id), std::ios::binary | std::ios::app);
    out << std::string("\x40\x00\x00", 3);  // the start of a frame header, cut off
  }
  REQUIRE_FALSE(store.read_events(id).warning.empty());
  ActiveRun run = store.open_run(id);
  REQUIRE_THAT(run.recovery_warning(), Catch::Contains("incomplete frame header"));
  REQUIRE(run.log().events().size() == 2);
  REQUIRE(run.append(Finished{10, std::string(64, 'a')}).sequence == 2);
}

TEST_CASE("runs are found by a unique id prefix of at least six digits", "[storage][run_store]") {
  ScratchDir dir;
  RunStore store(dir.path());
  const std::string a = "abcdef01" + std::string(56, '1');
  const std::string b = "abcdef02" + std::string(56, '2');
  const std::string c = "123456ff" + std::string(56, '3');
  const std::string short_id = "abcdef";  // a (short) id that is a prefix of the others
  for (const auto& id : {a, b, c}) store.create_run(id, "manifest " + id);
  REQUIRE(store.list_runs() == std::vector<std::string>{c, a, b});

  REQUIRE(store.resolve_run(a) == a);
  REQUIRE(store.resolve_run("abcdef01") == a);
  REQUIRE(store.resolve_run("ABCDEF02") == b);  // case-insensitive
  REQUIRE(store.resolve_run("123456") == c);

  REQUIRE_THROWS_WITH(store.resolve_run("12345"),
                      Catch::Contains("too short") && Catch::Contains("at least 6 hex digits"));
  REQUIRE_THROWS_WITH(store.resolve_run("abcdef"), Catch::Contains("ambiguous") &&
                                                       Catch::Contains(a) && Catch::Contains(b) &&
                                                       !Catch::Contains(c));
  REQUIRE_THROWS_AS(store.resolve_run("999999"), NotFoundError);
  REQUIRE_THROWS_WITH(store.resolve_run("999999"),
                      Catch::Contains("no run matches '999999' in store " + dir.path().string()));
  REQUIRE_THROWS_WITH(store.resolve_run("abcdeg"), Catch::Contains("expected hex digits"));

  // An exact id wins even when it also prefixes longer ids.
  store.create_run(short_id, "short");
  REQUIRE(store.resolve_run("abcdef") == short_id);
}

TEST_CASE("run ids are checked before they become paths", "[storage][run_store]") {
  ScratchDir dir;
  RunStore store(dir.path());
  REQUIRE_THROWS_AS(store.create_run("../../etc", "m"), std::invalid_argument);
  REQUIRE_THROWS_AS(store.run_directory("ABCDEF"), std::invalid_argument);
  REQUIRE_FALSE(store.has_run("nothing"));
  REQUIRE_THROWS_AS(store.open_run(id_of("absent")), NotFoundError);
  REQUIRE(fs::is_empty(dir.path()));
}
