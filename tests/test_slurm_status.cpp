// What `chute sweep --status` says without a scheduler to ask (provenance/batch/slurm_status.hpp):
// the store's word for every point, the scheduler column saying why it is unknown, and a
// refusal where a decision (submitting) would rest on a guess. With a cluster, the states
// are tested in test_slurm_cluster.cpp.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <string>

#include "provenance/batch/slurm_batch.hpp"
#include "provenance/batch/slurm_status.hpp"
#include "support/storage_fixtures.hpp"

using namespace chute;
using Catch::Matchers::Contains;

namespace {

// PATH without Slurm's commands for the lifetime of the object.
class NoSlurmPath {
 public:
  explicit NoSlurmPath(const std::string& empty_dir) {
    if (const char* p = std::getenv("PATH")) saved_ = p;
    ::setenv("PATH", empty_dir.c_str(), 1);
  }
  ~NoSlurmPath() { ::setenv("PATH", saved_.c_str(), 1); }

 private:
  std::string saved_;
};

}  // namespace

TEST_CASE("without squeue the status shows the store's states and says the scheduler is unknown",
          "[slurm_status]") {
  test::ScratchDir dir;
  const storage::RunStore store(dir.path() / "store");
  const auto batch = provenance::make_batch(
      store, "sweep",
      {{0, 2.0, 0.1, std::string(64, 'a'), "# a\n"}, {1, 2.0, 0.3, std::string(64, 'b'), "# b\n"}});
  provenance::write_batch(batch, provenance::job_script(batch, {}, "/bin/chute", store.root()));

  const std::filesystem::path empty = dir.path() / "bin";
  std::filesystem::create_directories(empty);
  NoSlurmPath no_slurm(empty.string());

  // Nothing submitted yet: the scheduler is not needed.
  auto points = provenance::batch_status(store, batch);
  REQUIRE(points.size() == 2);
  CHECK(points[0].state == "not submitted");
  CHECK(points[0].task.empty());

  provenance::record_submission(batch, {"41", {0, 1}});
  points = provenance::batch_status(store, batch, /*need_scheduler=*/false);
  CHECK(points[1].task == "41_1");
  CHECK(points[1].state == "not started");
  CHECK_FALSE(points[1].active);
  CHECK_THAT(points[1].scheduler, Contains("unknown") && Contains("squeue"));
  CHECK_THROWS_WITH(provenance::batch_status(store, batch), Contains("squeue"));
}
