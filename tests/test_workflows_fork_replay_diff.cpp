// End-to-end workflows on one parent run: a fork with changed parameters, a replayed
// window of the run, and the diff of a run with itself and with its fork.
#include <catch2/catch.hpp>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <variant>
#include <vector>

#include "core/sha256.hpp"
#include "experiments/batch_error.hpp"
#include "storage/events.hpp"
#include "storage/profiles_h5.hpp"
#include "storage/run_store.hpp"
#include "support/workflows_fixture.hpp"

using namespace chute;
using namespace chute::test::workflows;
using Catch::Matchers::Contains;
using chute::test::CommandResult;
using chute::test::ScratchDir;
namespace fs = std::filesystem;

namespace {

// Equal bit for bit, NaN included (== would call two NaNs different).
bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](double x, double y) {
           return std::bit_cast<std::uint64_t>(x) == std::bit_cast<std::uint64_t>(y);
         });
}

}  // namespace

TEST_CASE(
    "workflows: a fork with less friction gets its own id, starts from the parent's "
    "checkpoint, then diverges, leaves the parent untouched and refuses a geometry change",
    "[workflows]") {
  const Parent& p = parent();
  ScratchDir dir;
  const fs::path store_dir = dir.path() / "store";
  copy_store(p.store, store_dir);
  const storage::RunStore store(store_dir);
  const auto parent_before = test::snapshot_directory(store.run_directory(p.id));
  const auto fork_point = p.status.checkpoints[1];

  const auto r = chute_ok(fork_args(p, store_dir));
  const std::string child = word_after(r, "fork");
  REQUIRE(child != p.id);
  REQUIRE(test::snapshot_directory(store.run_directory(p.id)) == parent_before);

  const auto events = store.read_events(child).events;
  REQUIRE(events.size() >= 4);
  REQUIRE(std::holds_alternative<storage::RunCreated>(events[0].body));
  const auto* forked = std::get_if<storage::Forked>(&events[1].body);
  REQUIRE(forked != nullptr);
  REQUIRE(forked->parent_run_id == p.id);
  REQUIRE(forked->parent_step == fork_point.step);
  REQUIRE(forked->parent_checkpoint == fork_point.address);
  REQUIRE(forked->overrides == "contact.friction = 0.3\n");
  REQUIRE(forked->note == "less friction");
  // The manifest records the lineage; the id is its hash.
  const std::string& canonical = std::get<storage::RunCreated>(events[0].body).manifest;
  REQUIRE(core::sha256_hex(canonical) == child);
  REQUIRE_THAT(canonical, Contains("[fork]\nparent_checkpoint = \"" + fork_point.address +
                                   "\"\nparent_run = \"" + p.id +
                                   "\"\nparent_step = " + std::to_string(fork_point.step) +
                                   "\n[fork.set]\ncontact.friction = "));

  const auto status = store.status(child);
  REQUIRE(status.finished);
  REQUIRE(status.checkpoints.front().step == fork_point.step);
  REQUIRE(status.checkpoints.front().digest == fork_point.digest);
  REQUIRE(status.finished_at->step == p.status.finished_at->step);  // flow time continues
  std::size_t compared = 0;
  for (const auto& d : status.digests) {
    if (d.step <= fork_point.step) continue;
    const auto theirs = p.status.digest_at(d.step);
    REQUIRE(theirs);
    REQUIRE(*theirs != d.digest);
    ++compared;
  }
  REQUIRE(compared >= 2);

  // The child's profiles carry the parent's samples up to the fork, then its own.
  const auto mine = storage::read_profiles(store.profiles_path(child));
  const auto theirs = storage::read_profiles(store.profiles_path(p.id));
  REQUIRE(mine.profiles.size() == theirs.profiles.size());
  for (std::size_t k = 0; k < mine.profiles.size(); ++k) {
    REQUIRE(mine.profiles[k].step == theirs.profiles[k].step);
    REQUIRE(mine.profiles[k].time == theirs.profiles[k].time);
    if (mine.profiles[k].step <= fork_point.step)
      REQUIRE(same_bits(mine.profiles[k].profile.phi_c, theirs.profiles[k].profile.phi_c));
  }

  const auto ls = chute_ok({"ls", "--store", store_dir.string()});
  REQUIRE_THAT(ls.out,
               Contains("fork of " + p.id.substr(0, 12) + "@" + std::to_string(fork_point.step)));
  // The parent's line: finished, its whole flow time out of its duration, alpha 2, f_c 0.5.
  REQUIRE_THAT(ls.out,
               Contains(p.id.substr(0, 12) + "   finished") && Contains("0.6 / 0.6      2    0.5"));
  REQUIRE_THAT(chute_ok({"log", child, "--store", store_dir.string()}).out,
               Contains("forked  from run " + p.id));
  REQUIRE_THAT(chute_ok({"reproduce", child, "--store", store_dir.string()}).out,
               Contains("identical at all"));

  // Repeating the command finds the fork and reports it, with the same digest.
  const auto again = chute_ok(fork_args(p, store_dir));
  REQUIRE(word_after(again, "digest") == word_after(r, "digest"));

  const auto before = test::snapshot_directory(store_dir);
  const std::string at = p.id.substr(0, 12) + "@" + std::to_string(fork_point.step);
  struct Refusal {
    std::vector<std::string> args;
    std::string says;
  };
  for (const auto& bad : std::vector<Refusal>{
           {{"--set", "geometry.length=10"}, "geometry.length cannot change at a fork"},
           {{"--set", "particles.alpha=3"}, "particles.alpha cannot change at a fork"},
           {{"--set", "run.dt=1.8e-4"}, "a fork may only make dt smaller"},
           {{"--set", "run.dt=7e-5"}, "is not a whole number of steps of the new dt"},
           {{"--set", "contact.friction=-1"}, "contact.friction"},
           {{"--set", "run.duration=0.05"}, "run.duration"},
       }) {
    std::vector<std::string> args = {"fork", at, "--store", store_dir.string()};
    args.insert(args.end(), bad.args.begin(), bad.args.end());
    const auto refused = chute_cmd(args);
    INFO(refused.describe());
    REQUIRE(refused.exit_code != 0);
    REQUIRE_THAT(refused.err, Contains(bad.says));
  }
  const auto off = chute_cmd({"fork", p.id + "@" + std::to_string(fork_point.step + 1), "--set",
                              "contact.friction=0.3", "--store", store_dir.string()});
  REQUIRE(off.exit_code != 0);
  REQUIRE_THAT(off.err, Contains("no checkpoint at step " + std::to_string(fork_point.step + 1)));
  REQUIRE(test::snapshot_directory(store_dir) == before);
}

TEST_CASE(
    "workflows: a replayed window passes the recorded digests, and its fine "
    "kinetic-energy series equals the run's at the shared steps exactly",
    "[workflows]") {
  const Parent& p = parent();
  ScratchDir dir;
  const fs::path store_dir = dir.path() / "store";
  copy_store(p.store, store_dir);
  const storage::RunStore store(store_dir);
  // From flow time 0.1 (between the first two checkpoints) to 0.45, sampling every 40
  // steps (the run's kinetic energy is every 200, its profiles every 600).
  const auto r = chute_ok({"replay", p.id.substr(0, 12), "--from", "0.1", "--to", "0.45", "--every",
                           "0.006", "--store", store_dir.string()});
  const auto status = store.status(p.id);
  REQUIRE(status.slices.size() == 1);
  const auto slice = status.slices.front();
  const std::uint64_t flow_start = p.status.checkpoints.front().step;
  REQUIRE(slice.from_step == flow_start + 667);
  REQUIRE(slice.to_step == flow_start + 3000);
  REQUIRE(slice.output_file == "slices/" + std::to_string(slice.from_step) + "-" +
                                   std::to_string(slice.to_step) + ".h5");
  // It starts from the last checkpoint at or before the window, the run's second.
  const auto start = p.status.checkpoint_at_or_before(slice.from_step);
  REQUIRE(start->step == p.status.checkpoints[1].step);
  REQUIRE_THAT(r.out, Contains("from the checkpoint at step " + std::to_string(start->step)));
  std::size_t passed = 0;
  for (const auto& d : p.status.digests)
    if (d.step > start->step && d.step <= slice.to_step) ++passed;
  REQUIRE_THAT(r.out, Contains(std::to_string(passed) + " recorded digests verified"));

  const auto fine = storage::read_profiles(store.run_directory(p.id) / slice.output_file);
  const auto coarse = storage::read_profiles(store.profiles_path(p.id));
  REQUIRE(fine.kinetic_energy.size() == (slice.to_step - slice.from_step) / 40 + 1);
  std::map<std::uint64_t, experiments::KineticEnergySample> by_step;
  for (const auto& e : fine.kinetic_energy) by_step.emplace(e.step, e);
  std::size_t shared = 0;
  for (const auto& e : coarse.kinetic_energy) {
    if (e.step < slice.from_step || e.step > slice.to_step) continue;
    INFO("step " << e.step);
    const auto it = by_step.find(e.step);
    REQUIRE(it != by_step.end());
    REQUIRE(it->second.time == e.time);
    REQUIRE(it->second.translational == e.translational);
    REQUIRE(it->second.rotational == e.rotational);
    ++shared;
  }
  REQUIRE(shared >= 10);
  std::size_t shared_profiles = 0;
  for (const auto& c : coarse.profiles) {
    for (const auto& f : fine.profiles) {
      if (f.step != c.step) continue;
      REQUIRE(same_bits(f.profile.phi, c.profile.phi));
      REQUIRE(same_bits(f.profile.phi_c, c.profile.phi_c));
      REQUIRE(same_bits(f.profile.vx, c.profile.vx));
      REQUIRE(f.segregation.index == c.segregation.index);
      ++shared_profiles;
    }
  }
  REQUIRE(shared_profiles >= 3);

  // A window already sliced is reported, not redone; one past the run's end is refused.
  // (Replay takes the run's lock, whose file holds the pid of the last holder.)
  auto is_lock = [](const std::string& f) { return fs::path(f).filename() == "lock"; };
  const auto before = test::snapshot_directory(store_dir, is_lock);
  REQUIRE_THAT(
      chute_ok({"replay", p.id, "--from", "0.1", "--to", "0.45", "--store", store_dir.string()})
          .out,
      Contains("already recorded"));
  const auto late =
      chute_cmd({"replay", p.id, "--from", "0.5", "--to", "5", "--store", store_dir.string()});
  REQUIRE(late.exit_code != 0);
  REQUIRE_THAT(late.err, Contains("recorded steps only up to flow time 0.6"));
  REQUIRE(test::snapshot_directory(store_dir, is_lock) == before);
  REQUIRE_THAT(chute_ok({"bursts", p.id, "--store", store_dir.string()}).out, Contains("0 bursts"));
  REQUIRE(chute_cmd({"replay", p.id, "--burst", "1", "--store", store_dir.string()}).exit_code !=
          0);
}

TEST_CASE("workflows: a run diffed with itself is exactly zero, with its fork it is not",
          "[workflows]") {
  const Parent& p = parent();
  ScratchDir dir;
  const fs::path store_dir = dir.path() / "store";
  copy_store(p.store, store_dir);
  const std::string child = word_after(chute_ok(fork_args(p, store_dir)), "fork");

  // The table rows: field, L2 (z), max (z), points, L2 (z/H), max (z/H), points.
  auto rows = [](const CommandResult& r) {
    std::map<std::string, std::vector<std::string>> out;
    std::istringstream in(r.out);
    for (std::string line; std::getline(in, line);) {
      std::istringstream l(line);
      std::vector<std::string> cells;
      for (std::string c; l >> c;) cells.push_back(c);
      if (cells.size() == 7 && (cells[0] == "phi_c" || cells[0] == "phi" || cells[0] == "vx"))
        out[cells[0]] = cells;
    }
    return out;
  };
  const fs::path png = dir.path() / "self.png";
  const auto self = chute_ok({"diff", p.id.substr(0, 12), p.id.substr(0, 12), "-o", png.string(),
                              "--store", store_dir.string()});
  REQUIRE(fs::file_size(png) > 1000);
  // Each run's line says whether its averaged window was steady, as its summary does.
  const auto summary = storage::read_profiles(storage::RunStore(store_dir).profiles_path(p.id));
  REQUIRE(summary.summary);
  REQUIRE_THAT(self.out, Contains(summary.summary->steady.steady ? " yes" : " NOT steady"));
  const auto self_rows = rows(self);
  REQUIRE(self_rows.size() == 3);
  for (const auto& [field, cells] : self_rows) {
    INFO(field);
    REQUIRE(cells[1] == "0");
    REQUIRE(cells[2] == "0");
    REQUIRE(cells[4] == "0");
    REQUIRE(cells[5] == "0");
    REQUIRE(std::stoi(cells[3]) > 10);
  }

  const auto with_fork = chute_ok(
      {"diff", p.id, child, "--field", "phi_c,phi,vx", "--no-plot", "--store", store_dir.string()});
  bool any_nonzero = false;
  for (const auto& [field, cells] : rows(with_fork)) any_nonzero = any_nonzero || cells[1] != "0";
  REQUIRE(any_nonzero);
  REQUIRE(rows(with_fork).at("vx")[1] != "0");
  // Before the fork the two share their samples.
  for (const auto& [field, cells] : rows(chute_ok(
           {"diff", p.id, child, "--window", "0:0.1", "--no-plot", "--store", store_dir.string()})))
    REQUIRE(cells[1] == "0");

  const auto bad =
      chute_cmd({"diff", p.id, child, "--field", "phi,speed", "--store", store_dir.string()});
  REQUIRE(bad.exit_code != 0);
  REQUIRE_THAT(bad.err, Contains("unknown profile field \"speed\""));
}

TEST_CASE("workflows: diff --json gives each run's mean index with its batch standard error",
          "[workflows]") {
  const Parent& p = parent();
  const auto r = chute_ok({"diff", p.id, p.id, "--window", "0:1e9", "--json", "--no-plot",
                           "--store", p.store.string()});
  // The same number from the profile file: every sample's raw index, in 5 batches.
  const auto data = storage::read_profiles(storage::RunStore(p.store).profiles_path(p.id));
  std::vector<double> t, index;
  for (const auto& s : data.profiles) t.push_back(s.time), index.push_back(s.segregation.index);
  REQUIRE(t.size() >= experiments::kWindowBatches);
  const double inf = std::numeric_limits<double>::infinity();
  const double expected = experiments::batch_standard_error(t, index, -inf, inf);
  REQUIRE(std::isfinite(expected));
  REQUIRE(expected > 0.0);
  const std::string key = "\"index_mean_error\":";
  const auto at = r.out.find(key);
  INFO(r.out);
  REQUIRE(at != std::string::npos);
  REQUIRE(std::stod(r.out.substr(at + key.size())) == expected);  // %.17g reads back exactly
  // The table shows it beside the mean, to the error's two digits.
  const auto table = chute_ok({"diff", p.id, p.id, "--window", "0:1e9", "--no-plot", "--store",
                               p.store.string()});
  REQUIRE_THAT(table.out, Contains(" +- "));
}
