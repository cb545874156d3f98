// End-to-end: a disk that fills during the final profiles write of `run`, `fork` and
// `replay` (issue 28, item 2). The disk is filled on demand by support/enospc_preload.c:
// the Nth write call to the file being written (the final rewrite, `.rewrite`) and every
// one after it fail with ENOSPC. For N across the whole write, from the file's creation to
// the last metadata block HDF5 writes as it closes, the outcome must be one of two: the
// command succeeds and the file it recorded is valid HDF5 with the recorded hash, or it
// fails naming the disk, the run is recorded failed (never finished), nothing half-written
// is left, and a resume (for a replay: the same replay again) gives the reference bits.
// Before the fix, a full disk at the closing writes left an invalid profiles.h5 recorded
// as finished, with its hash.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "storage/profiles_h5.hpp"
#include "storage/profiles_integrity.hpp"
#include "storage/run_store.hpp"
#include "support/workflows_fixture.hpp"

using namespace chute;
using namespace chute::test::workflows;
using Catch::Matchers::Contains;
using chute::test::CommandResult;
using chute::test::ScratchDir;
namespace fs = std::filesystem;

namespace {

constexpr const char* kFinalWrite = ".rewrite";  // storage/h5_handles.cpp temporary_name

// `chute ARGS` with the disk full from the `at`th write call to the final profiles write
// (0: never), counting those calls into `count_file` if it is given.
CommandResult chute_disk(const std::vector<std::string>& args, unsigned long at,
                         const fs::path& count_file = {}) {
  ScopedEnv preload("LD_PRELOAD", CHUTE_ENOSPC_PRELOAD);
  ScopedEnv path("CHUTE_TEST_ENOSPC_PATH", kFinalWrite);
  ScopedEnv when("CHUTE_TEST_ENOSPC_AT", at == 0 ? "" : std::to_string(at));
  ScopedEnv count("CHUTE_TEST_ENOSPC_COUNT", count_file.string());
  return chute_cmd(args);
}

// The write calls of the final write, measured by running the command once with a disk
// that never fills.
unsigned long final_write_calls(const std::vector<std::string>& args, const fs::path& dir) {
  const fs::path count = dir / "count";
  const CommandResult r = chute_disk(args, 0, count);
  INFO(r.describe());
  REQUIRE(r.exit_code == 0);
  std::ifstream in(count);
  unsigned long calls = 0, n = 0;
  while (in >> n) calls += n;
  fs::remove(count);
  return calls;
}

// Every call of the first and last 12 (the file's creation, and the closing writes of its
// datasets and metadata), and about 25 spread between them.
std::vector<unsigned long> failure_points(unsigned long calls) {
  std::set<unsigned long> at;
  const unsigned long stride = std::max(1ul, calls / 25);
  for (unsigned long k = 1; k <= calls; ++k)
    if (k <= 12 || k + 12 > calls || k % stride == 0) at.insert(k);
  return {at.begin(), at.end()};
}

// No temporary file (a half-written profile file, slice or staged copy) is left in the run.
void require_no_temporaries(const fs::path& run_dir) {
  for (const auto& e : fs::recursive_directory_iterator(run_dir))
    REQUIRE_FALSE(e.path().filename().string().starts_with(".tmp-"));
}

// Every object in the store still holds its bytes.
void require_objects_intact(const fs::path& store) {
  const storage::RunStore s(store);
  for (const auto& address : s.objects().list()) REQUIRE_NOTHROW(s.objects().get(address));
}

// The file a finished run recorded is what it says: its hash, and HDF5 reads it whole.
void require_valid_profiles(const storage::RunStore& s, const std::string& id) {
  const storage::RunStatus status = s.status(id);
  REQUIRE_NOTHROW(storage::verify_run_profiles(s.profiles_path(id), status));
  REQUIRE_NOTHROW(storage::read_profiles(s.profiles_path(id)));
}

// The sweep for a verb that ends a run (run, fork): `command` on a copy of `before` (a store
// folder, or none), the run `id` it writes.
void sweep_run_verb(const std::vector<std::string>& command_without_store,
                    const fs::path& before, const std::string& id, const ScratchDir& dir) {
  auto in = [&](const fs::path& store) {
    std::vector<std::string> a = command_without_store;
    a.insert(a.end(), {"--store", store.string()});
    return a;
  };
  auto fresh = [&](const std::string& name) {
    const fs::path store = dir.path() / name;
    if (!before.empty()) copy_store(before, store);
    return store;
  };
  const fs::path reference = fresh("reference");
  const unsigned long calls = final_write_calls(in(reference), dir.path());
  REQUIRE(calls > 12);
  const storage::RunStore ref(reference);
  const std::string ref_digest = ref.status(id).checkpoints.back().digest;
  const std::string ref_profiles = test::read_file(ref.profiles_path(id));

  std::size_t failed = 0;
  for (const unsigned long at : failure_points(calls)) {
    INFO("disk full from write call " << at << " of " << calls);
    const fs::path store = fresh("at-" + std::to_string(at));
    const CommandResult r = chute_disk(in(store), at);
    INFO(r.describe());
    REQUIRE(r.signal == 0);
    const storage::RunStore s(store);
    require_objects_intact(store);
    require_no_temporaries(s.run_directory(id));
    if (r.exit_code == 0) {
      REQUIRE(s.status(id).finished);
      require_valid_profiles(s, id);
      continue;
    }
    ++failed;
    REQUIRE(r.exit_code == 1);
    REQUIRE_THAT(r.err, Contains("No space left on device"));
    const storage::RunStatus status = s.status(id);
    REQUIRE_FALSE(status.finished);
    REQUIRE(status.failure.has_value());
    const CommandResult resumed = chute_cmd({"resume", id, "--store", store.string()});
    INFO(resumed.describe());
    REQUIRE(resumed.exit_code == 0);
    REQUIRE(s.status(id).checkpoints.back().digest == ref_digest);
    REQUIRE(test::read_file(s.profiles_path(id)) == ref_profiles);
  }
  // The disk did fill: every one of these write calls is one the file needs.
  REQUIRE(failed == failure_points(calls).size());
}

}  // namespace

TEST_CASE("full disk: the final profiles write of run fails cleanly at every write, and resume completes it",
          "[e2e][full-disk]") {
  const Parent& p = parent();
  ScratchDir dir;
  sweep_run_verb({"run", wf_manifest().string(), "--threads", "1"}, {}, p.id, dir);
}

TEST_CASE("full disk: the final profiles write of fork fails cleanly at every write, and resume completes it",
          "[e2e][full-disk]") {
  const Parent& p = parent();
  ScratchDir dir;
  // The fork's id: that of the same fork in a copy of the parent's store.
  const fs::path probe = dir.path() / "probe";
  copy_store(p.store, probe);
  const auto forked = chute_ok(fork_args(p, probe));
  const std::string child = word_after(forked, "run");
  std::vector<std::string> fork = fork_args(p, probe);
  fork.resize(fork.size() - 2);  // without its --store
  sweep_run_verb(fork, p.store, child, dir);
}

TEST_CASE("full disk: the final write of a replayed slice fails cleanly at every write, and the same replay then succeeds",
          "[e2e][full-disk]") {
  const Parent& p = parent();
  ScratchDir dir;
  auto replay = [&](const fs::path& store) {
    return std::vector<std::string>{"replay", p.id, "--from", "0.09", "--to", "0.27", "--every",
                                    "0.03", "--store", store.string()};
  };
  const fs::path reference = dir.path() / "reference";
  copy_store(p.store, reference);
  const unsigned long calls = final_write_calls(replay(reference), dir.path());
  REQUIRE(calls > 12);
  const storage::RunStatus ref = storage::RunStore(reference).status(p.id);
  REQUIRE(ref.slices.size() == 1);
  const std::string ref_slice =
      test::read_file(storage::RunStore(reference).run_directory(p.id) / ref.slices[0].output_file);

  for (const unsigned long at : failure_points(calls)) {
    INFO("disk full from write call " << at << " of " << calls);
    const fs::path store = dir.path() / ("at-" + std::to_string(at));
    copy_store(p.store, store);
    const CommandResult r = chute_disk(replay(store), at);
    INFO(r.describe());
    REQUIRE(r.signal == 0);
    REQUIRE(r.exit_code == 1);
    REQUIRE_THAT(r.err, Contains("No space left on device"));
    const storage::RunStore s(store);
    require_no_temporaries(s.run_directory(p.id));
    require_objects_intact(store);
    // The run is as it was: no slice recorded, nothing published, still finished.
    REQUIRE(s.status(p.id).slices.empty());
    REQUIRE(s.status(p.id).finished);
    REQUIRE_FALSE(fs::exists(s.run_directory(p.id) / ref.slices[0].output_file));
    const CommandResult again = chute_cmd(replay(store));
    INFO(again.describe());
    REQUIRE(again.exit_code == 0);
    REQUIRE(test::read_file(s.run_directory(p.id) / ref.slices[0].output_file) == ref_slice);
  }
}
