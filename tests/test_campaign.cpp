// Campaigns (provenance/batch/campaign.hpp, `chute campaign`): planning a grid from one file with
// per-alpha geometry, the errors a bad file gets, and the life of a campaign through the
// real binary: run, publish, reproduce a published point from its folder (whole and
// --until), and a campaign stopped by its wall-time budget carried to a fresh store by the
// repository's files alone, finishing with the same digests as one never interrupted; one
// stopped by SIGTERM carries its points all the same.
#include <catch2/catch.hpp>

#include <signal.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <stdexcept>
#include <string>
#include <thread>
#include <variant>
#include <vector>

#include "provenance/batch/campaign.hpp"
#include "provenance/manifest/canonical.hpp"
#include "storage/events.hpp"
#include "storage/run_store.hpp"
#include "support/background_process.hpp"
#include "support/cli_runner.hpp"
#include "support/storage_fixtures.hpp"

using namespace chute;
using Catch::Matchers::Contains;
using chute::test::CommandResult;
using chute::test::ScratchDir;
namespace fs = std::filesystem;

namespace {

// Two alphas x two f_c of the tiny pile; `duration` of flow.
std::string tiny_campaign(double duration, const std::string& results = "results") {
  return "name = \"t\"\nresults = \"" + results +
         "\"\n"
         "[grid]\nalpha = [2.0, 3.0]\ncoarse_mass_fraction = [0.3, 0.6]\n"
         "[manifest]\npreset = \"tiny\"\n"
         "[manifest.run]\nduration = " +
         std::to_string(duration) +
         "\nsettle_max_time = 0.5\ncheckpoint_every = 0.15\n"
         "[manifest.output]\nprofile_every = 0.15\naverage_window = 0.3\n"
         "kinetic_energy_every = 0.05\n"
         "[per_alpha.\"3\".geometry]\nlength = 9.0\nwidth = 9.0\n";
}

fs::path write_file(const fs::path& file, const std::string& text) {
  fs::create_directories(file.parent_path());
  std::ofstream(file, std::ios::binary) << text;
  return file;
}

CommandResult chute_cmd(std::vector<std::string> args) {
  args.insert(args.begin(), CHUTE_BINARY);
  return test::run_command(args, std::chrono::seconds(600));
}

CommandResult chute_ok(const std::vector<std::string>& args) {
  CommandResult r = chute_cmd(args);
  INFO("chute " << args.front() << " " << (args.size() > 1 ? args[1] : "") << ": " << r.describe());
  REQUIRE(r.exit_code == 0);
  return r;
}

std::string final_digest(const fs::path& store, const std::string& id) {
  const auto s = storage::RunStore(store).status(id);
  REQUIRE(s.finished);
  return s.finished_at->digest;
}

}  // namespace

TEST_CASE("campaign: one file plans the grid, per-alpha tables merged over the manifest",
          "[campaign]") {
  ScratchDir dir;
  const fs::path file = write_file(dir.path() / "c.toml", tiny_campaign(0.3));
  const auto c = provenance::load_campaign(file);
  REQUIRE(c.name == "t");
  REQUIRE(c.results == (dir.path() / "results").lexically_normal());
  REQUIRE(c.points.size() == 4);
  REQUIRE(c.points[0].label == "a2-fc0.3");
  REQUIRE(c.points[3].label == "a3-fc0.6");
  for (const auto& p : c.points) {
    INFO(p.label);
    const auto& m = p.point.manifest;
    REQUIRE(m.particles.alpha == p.point.alpha);
    REQUIRE(m.particles.coarse_mass_fraction == p.point.coarse_mass_fraction);
    REQUIRE(m.run.duration == 0.3);
    // The tiny preset's 8 x 6 base, replaced for alpha 3 only.
    REQUIRE(m.geometry.length == (p.point.alpha == 3.0 ? 9.0 : 8.0));
    REQUIRE(m.geometry.width == (p.point.alpha == 3.0 ? 9.0 : 6.0));
    REQUIRE(p.point.run_id == provenance::manifest_run_id(m));
  }
  // The same point written as a plain manifest is the same run.
  const fs::path single = write_file(
      dir.path() / "one.toml",
      "preset = \"tiny\"\n[particles]\nalpha = 3.0\ncoarse_mass_fraction = 0.6\n"
      "[geometry]\nlength = 9.0\nwidth = 9.0\n"
      "[run]\nduration = 0.3\nsettle_max_time = 0.5\ncheckpoint_every = 0.15\n"
      "[output]\nprofile_every = 0.15\naverage_window = 0.3\nkinetic_energy_every = 0.05\n");
  REQUIRE(provenance::manifest_run_id(provenance::load_manifest(single)) ==
          c.points[3].point.run_id);
}

TEST_CASE("campaign: variants multiply the grid, each patch merged last, named in the label",
          "[campaign]") {
  ScratchDir dir;
  const std::string variants =
      "[variants.stacked.initial]\nlayout = \"stacked\"\n"
      "[variants.mixed.initial]\nlayout = \"mixed\"\n"
      "[variants.mixed.run]\nduration = 0.6\n";
  const fs::path file = write_file(dir.path() / "c.toml", tiny_campaign(0.3) + variants);
  const auto c = provenance::load_campaign(file);
  REQUIRE(c.points.size() == 8);
  std::vector<std::string> labels;
  for (const auto& p : c.points) labels.push_back(p.label);
  // Variants in name order within each (alpha, f_c).
  REQUIRE(labels == std::vector<std::string>{"a2-fc0.3-mixed", "a2-fc0.3-stacked", "a2-fc0.6-mixed",
                                             "a2-fc0.6-stacked", "a3-fc0.3-mixed",
                                             "a3-fc0.3-stacked", "a3-fc0.6-mixed",
                                             "a3-fc0.6-stacked"});
  for (const auto& p : c.points) {
    INFO(p.label);
    const bool mixed = p.variant == "mixed";
    REQUIRE(p.point.manifest.initial.layout == (mixed ? "mixed" : "stacked"));
    REQUIRE(p.point.manifest.run.duration == (mixed ? 0.6 : 0.3));
    REQUIRE(p.point.manifest.geometry.length == (p.point.alpha == 3.0 ? 9.0 : 8.0));
  }
  // Their rows say which variant each is, in a last column; a campaign without variants has
  // none.
  storage::RunStore empty(dir.path() / "store");
  const std::string csv = provenance::summary_csv(provenance::campaign_rows(empty, c));
  REQUIRE_THAT(csv.substr(0, csv.find('\n')), Contains(",index_window_error_raw,variant"));
  REQUIRE_THAT(csv, Contains("not started,0,0.6,,,,,-,0,,,,mixed\n"));
  const auto plain =
      provenance::load_campaign(write_file(dir.path() / "p.toml", tiny_campaign(0.3)));
  const std::string plain_csv = provenance::summary_csv(provenance::campaign_rows(empty, plain));
  REQUIRE(plain_csv.substr(0, plain_csv.find('\n')).ends_with(",index_window_error_raw"));

  auto refused = [&](const std::string& text, const std::string& expected) {
    const fs::path bad = write_file(dir.path() / "bad.toml", tiny_campaign(0.3) + text);
    INFO(text);
    REQUIRE_THROWS_WITH(provenance::load_campaign(bad),
                        Contains(bad.string()) && Contains(expected));
  };
  refused("[variants]\n", "variants: expected tables");
  refused("[variants.\"a b\".initial]\nlayout = \"mixed\"\n", "expected a name of letters");
  // Two variants that give the same manifest are one point twice.
  refused("[variants.x.initial]\nlayout = \"mixed\"\n[variants.y.initial]\nlayout = \"mixed\"\n",
          "appears twice");
}

TEST_CASE(
    "campaign: points run least work left first, so a started point goes before a new "
    "one of the same cost",
    "[campaign]") {
  // Three starts of one pile, equal in cost: in name order (inverted, mixed, stacked) until
  // one has a recorded run; then the started ones lead, the furthest first. A variant added
  // to a running campaign must not take the job of a point already under way.
  ScratchDir dir;
  const std::string text =
      "name = \"b\"\nresults = \"results\"\n[grid]\nalpha = [2.0]\ncoarse_mass_fraction = [0.3]\n"
      "[manifest]\npreset = \"tiny\"\n"
      "[variants.stacked.initial]\nlayout = \"stacked\"\n"
      "[variants.mixed.initial]\nlayout = \"mixed\"\n"
      "[variants.inverted.initial]\nlayout = \"inverted\"\n";
  auto c = provenance::load_campaign(write_file(dir.path() / "b.toml", text));
  REQUIRE(c.points.size() == 3);
  auto order = [&] {
    std::vector<std::string> ids;
    for (const auto& p : provenance::execution_order(c)) ids.push_back(p.run_id);
    return ids;
  };
  auto id_of = [&](const std::string& variant) {
    for (const auto& p : c.points)
      if (p.variant == variant) return p.point.run_id;
    FAIL("no variant " << variant);
    return std::string();
  };
  auto point = [&](const std::string& variant) -> provenance::CampaignPoint& {
    for (auto& p : c.points)
      if (p.variant == variant) return p;
    throw std::logic_error("no variant " + variant);
  };
  REQUIRE(point("mixed").particle_steps() == point("inverted").particle_steps());
  REQUIRE(order() == std::vector<std::string>{id_of("inverted"), id_of("mixed"), id_of("stacked")});
  point("stacked").steps_left = point("stacked").steps - 10;
  point("mixed").steps_left = point("mixed").steps - 20;
  REQUIRE(point("mixed").particle_steps_left() < point("stacked").particle_steps_left());
  REQUIRE(order() == std::vector<std::string>{id_of("mixed"), id_of("stacked"), id_of("inverted")});
  point("inverted").steps_left = 0;  // its run finished, not yet published
  REQUIRE(point("inverted").particle_steps_left() == 0.0);
  REQUIRE(order().front() == id_of("inverted"));
}

TEST_CASE(
    "campaign: a start other than the stacked one is judged by its raw index, and f_c* comes "
    "from the stacked starts alone",
    "[campaign]") {
  // Two points at one alpha and f_c (the bracket of issue 26) and one more f_c. A mixed
  // start's index begins near 0, so its "normalized" index (here -40 from -0.2 / 0.005) is
  // noise: the row must show the raw one, and it must not cross the stacked curve.
  auto row = [](double fc, bool stacked, double normalized, double raw) {
    provenance::CampaignRow r;
    r.alpha = 8.0;
    r.coarse_mass_fraction = fc;
    r.normalizable = stacked;
    r.index_final = r.index_window_mean = normalized;
    r.index_final_raw = r.index_window_mean_raw = raw;
    r.state = "finished";
    r.steady = "yes";
    return r;
  };
  const std::vector<provenance::CampaignRow> rows = {
      row(0.3, false, -40.0, -0.2), row(0.3, true, 0.25, 0.24), row(0.5, true, 0.6, 0.58)};
  REQUIRE(rows[0].judged_index_final() == -0.2);
  REQUIRE(rows[0].judged_index_window_mean() == -0.2);
  REQUIRE(rows[1].judged_index_window_mean() == 0.25);
  const auto f = provenance::fc_star(rows);
  REQUIRE(f.size() == 1);
  REQUIRE(f[0].points == 2);  // the stacked starts
  REQUIRE_FALSE(std::isfinite(f[0].value));
  REQUIRE(f[0].below_grid);  // both stacked points usual: f_c* below 0.3
  // With the mixed row counted as a curve point, its -40 would put a crossing at 0.3.
  const std::string csv = provenance::summary_csv(rows);
  REQUIRE_THAT(csv.substr(0, csv.find('\n')),
               Contains("index_final,index_window_mean,index_final_raw,index_window_mean_raw,"));
  REQUIRE_THAT(csv, Contains(",-40,-40,-0.2,-0.2,yes,"));
  // The window means' standard errors follow H; none known here, so empty cells.
  REQUIRE_THAT(csv.substr(0, csv.find('\n')),
               Contains(",flow_height,index_window_error,index_window_error_raw"));
  auto with_errors = rows;
  with_errors[1].index_window_error = 0.0125;
  with_errors[1].index_window_error_raw = 0.011;
  REQUIRE(with_errors[1].judged_index_window_error() == 0.0125);
  REQUIRE(with_errors[0].judged_index_window_error() != with_errors[0].judged_index_window_error());
  const std::string csv2 = provenance::summary_csv(with_errors);
  REQUIRE_THAT(csv2, Contains(",0.25,0.25,0.24,0.24,yes,0,"));
  REQUIRE_THAT(csv2, Contains(",0.0125,0.011\n"));
}

TEST_CASE("campaign: a bad file is refused naming the file and the key", "[campaign]") {
  ScratchDir dir;
  auto refused = [&](const std::string& text, const std::string& expected) {
    const fs::path file = write_file(dir.path() / "bad.toml", text);
    INFO(text);
    REQUIRE_THROWS_WITH(provenance::load_campaign(file),
                        Contains(file.string()) && Contains(expected));
  };
  const std::string good = tiny_campaign(0.3);
  refused("colour = 1\n" + good, "colour: unknown key");
  // A manifest key is checked as in any manifest, and the point named.
  refused(good + "[manifest.geometry.tilt]\n", "(point a2-fc0.3)");
  refused("name = \"t\"\n[grid]\nalpha = [2.0]\ncoarse_mass_fraction = [0.5]\n[manifest]\n",
          "results: expected a folder");
  refused(
      "name = \"t\"\nresults = \"r\"\n[grid]\nalpha = []\ncoarse_mass_fraction = [0.5]\n"
      "[manifest]\n",
      "grid.alpha: expected a non-empty array");
  refused(good + "[per_alpha.\"5\".run]\nduration = 1.0\n", "per_alpha.5: alpha not in grid");
  refused(
      "name = \"t\"\nresults = \"r\"\n[grid]\nalpha = [2.0]\ncoarse_mass_fraction = [1.5]\n"
      "[manifest]\npreset = \"tiny\"\n",
      "particles.coarse_mass_fraction");
  // A box smaller than alpha 3 allows (minimum 2 (2 r_max + 0.5) = 7.6).
  refused(
      "name = \"t\"\nresults = \"r\"\n[grid]\nalpha = [3.0]\ncoarse_mass_fraction = [0.5]\n"
      "[manifest]\npreset = \"tiny\"\n[manifest.geometry]\nwidth = 6.0\n",
      "geometry");
  REQUIRE_THROWS_WITH(provenance::find_campaign("no-such-campaign"),
                      Contains("experiments/campaigns/no-such-campaign.toml"));
}

TEST_CASE(
    "campaign: run publishes every finished point, and `chute reproduce FOLDER` verifies "
    "its bits, wholly or --until a flow time",
    "[campaign][e2e]") {
  ScratchDir dir;
  const fs::path file = write_file(dir.path() / "c.toml", tiny_campaign(0.3));
  const fs::path store = dir.path() / "store";
  const auto r = chute_ok({"campaign", "run", file.string(), "--store", store.string(), "--jobs",
                           "2", "--threads", "1"});
  REQUIRE_THAT(r.out, Contains("campaign t finished"));
  const auto c = provenance::load_campaign(file);
  for (const auto& p : c.points) {
    const fs::path folder = provenance::published_folder(c, p);
    INFO(folder);
    REQUIRE(fs::is_regular_file(folder / "events.log"));
    REQUIRE(test::read_file(folder / "manifest.toml") ==
            storage::RunStore(store).status(p.point.run_id).manifest);
    REQUIRE_FALSE(fs::exists(provenance::carry_bundle(c, p)));
  }
  const fs::path record = provenance::published_folder(c, c.points[1]);
  REQUIRE_THAT(chute_ok({"reproduce", record.string()}).out, Contains("identical at all"));
  const auto early = chute_ok({"reproduce", record.string(), "--until", "0.15"});
  REQUIRE_THAT(early.out, Contains("up to flow time 0.15"));
  REQUIRE_THAT(early.out, Contains("later recorded steps not checked"));
  // A record whose manifest was edited is refused.
  write_file(record / "manifest.toml", test::read_file(record / "manifest.toml") + "# edited\n");
  const auto edited = chute_cmd({"reproduce", record.string()});
  REQUIRE(edited.exit_code != 0);
  REQUIRE_THAT(edited.err, Contains("manifest.toml"));

  const auto report = chute_ok({"campaign", "report", file.string(), "--store", store.string()});
  const std::string csv = test::read_file(c.results / "summary.csv");
  REQUIRE_THAT(csv, Contains("alpha,f_c,run_id,state,flow_time"));
  for (const auto& p : c.points) REQUIRE_THAT(csv, Contains(p.point.run_id + ",finished,0.3"));
  for (const char* png : {"segregation_index.png", "phi_c_window.png", "phi.png",
                          "phi_c_layers.png", "kinetic_energy.png"})
    REQUIRE(fs::file_size(c.results / png) > 1000);
  // A second run has nothing to do.
  REQUIRE_THAT(chute_ok({"campaign", "run", file.string(), "--store", store.string()}).err,
               Contains("done before") || !Contains("running"));
}

TEST_CASE(
    "campaign: stopped by its wall-time budget, carried to an empty store by its results "
    "folder alone, it finishes with the digests of an uninterrupted campaign",
    "[campaign][e2e]") {
  ScratchDir dir;
  const fs::path file = write_file(dir.path() / "c.toml", tiny_campaign(3.0));
  const fs::path first = dir.path() / "first";
  // A budget of about half a second, a third of what the whole campaign takes on a fast
  // machine: the first points stop with a checkpoint.
  const auto stopped = chute_cmd({"campaign", "run", file.string(), "--store", first.string(),
                                  "--hours", "0.00015", "--threads", "1"});
  INFO(stopped.describe());
  REQUIRE(stopped.exit_code == 0);
  REQUIRE_THAT(stopped.err, Contains("wall-time budget"));
  REQUIRE_THAT(stopped.out, Contains("points unfinished"));
  const auto c = provenance::load_campaign(file);
  std::size_t carried = 0;
  for (const auto& p : c.points) carried += fs::exists(provenance::carry_bundle(c, p));
  // Bound to their stopped runs, the points know what is left (execution_order's key): to
  // the flow's end once it has started, else to the planned total.
  auto bound = c;
  const storage::RunStore runs(first);
  provenance::bind_recorded_runs(runs, bound);
  for (const auto& p : bound.points) {
    INFO(p.label);
    if (!runs.has_run(p.point.run_id)) {
      REQUIRE_FALSE(p.steps_left);
      continue;
    }
    const auto s = runs.status(p.point.run_id);
    const auto& run = p.point.manifest.run;
    const std::uint64_t end =
        s.flow_start_step ? *s.flow_start_step + std::llround(run.duration / run.dt) : p.steps;
    REQUIRE(p.steps_left == end - s.last_step);
  }
  // status gives each stopped run's pace and time left from its log (run_pace.hpp).
  const auto status = chute_ok({"campaign", "status", file.string(), "--store", first.string()});
  REQUIRE_THAT(status.out, Contains("steps/s") && Contains("left"));
  const auto json =
      chute_ok({"campaign", "status", file.string(), "--store", first.string(), "--json"});
  REQUIRE_THAT(json.out, Contains("\"steps_per_second\":") && Contains("\"hours_left\":"));
  for (const auto& p : bound.points)
    if (runs.has_run(p.point.run_id) && p.steps_left && *p.steps_left > 0)
      for (const auto& e : runs.read_events(p.point.run_id).events)
        if (std::holds_alternative<storage::Advanced>(e.body))
          REQUIRE_THAT(status.out, Contains(" h\n"));  // a stopped run with a segment: its hours
  // Settling has no checkpoint, so a point stopped while settling carries nothing yet.
  INFO(stopped.err);

  // "A fresh machine": a new store; only the results folder travels.
  const fs::path second = dir.path() / "second";
  const auto resumed = chute_ok({"campaign", "run", file.string(), "--store", second.string(),
                                 "--jobs", "2", "--threads", "1"});
  REQUIRE_THAT(resumed.out, Contains("campaign t finished"));
  if (carried > 0) REQUIRE_THAT(resumed.err, Contains("imported the carried checkpoint"));
  for (const auto& p : c.points) REQUIRE_FALSE(fs::exists(provenance::carry_bundle(c, p)));

  // The same campaign never interrupted.
  ScratchDir other;
  const fs::path file2 = write_file(other.path() / "c.toml", tiny_campaign(3.0));
  const fs::path whole = other.path() / "store";
  chute_ok({"campaign", "run", file2.string(), "--store", whole.string(), "--jobs", "2"});
  // Every point is published now, whichever store ran it: its record holds its digests.
  for (const auto& p : c.points) {
    INFO(p.label);
    const auto record = provenance::published_status(c, p);
    REQUIRE(record);
    REQUIRE(record->finished_at->digest == final_digest(whole, p.point.run_id));
    // A stopped run recorded one more checkpoint, where it stopped; every step the
    // uninterrupted run recorded has the same digest in the record.
    std::map<std::uint64_t, std::string> recorded;
    for (const auto& d : record->digests) recorded.emplace(d.step, d.digest);
    REQUIRE(record->conflicting_steps.empty());
    for (const auto& d : storage::RunStore(whole).status(p.point.run_id).digests) {
      INFO("step " << d.step);
      REQUIRE(recorded.count(d.step) == 1);
      REQUIRE(recorded.at(d.step) == d.digest);
    }
    REQUIRE(test::read_file(provenance::published_folder(c, p) / "manifest.toml") ==
            test::read_file(other.path() / "results" / "points" / p.label / "manifest.toml"));
  }
}

TEST_CASE("campaign: stopped by SIGTERM, it still carries every stopped point and exits 143",
          "[campaign][e2e]") {
  // Before the fix the carry after a SIGTERM gave up on the stop request it was written
  // for: the process died in std::terminate, each bundle's temporary left in carry/ and
  // the bundles as old as the session's start.
  ScratchDir dir;
  const fs::path file = write_file(dir.path() / "c.toml", tiny_campaign(200.0));
  const fs::path store = dir.path() / "store";
  const auto c = provenance::load_campaign(file);
  test::Background campaign({"campaign", "run", file.string(), "--store", store.string(), "--jobs",
                             "2", "--threads", "1"});
  // Stopped once two points have flowing checkpoints (a checkpoint every 0.15 of 200).
  auto flowing_checkpoints = [&] {
    std::size_t n = 0;
    for (const auto& p : c.points) {
      try {
        const storage::RunStore s(store);
        if (!s.has_run(p.point.run_id)) continue;
        const auto st = s.status(p.point.run_id);
        n += st.flow_start_step && st.latest_checkpoint &&
             st.latest_checkpoint->step > *st.flow_start_step;
      } catch (const std::exception&) {
        // a store or log being created as we look
      }
    }
    return n;
  };
  for (int i = 0; i < 6000 && flowing_checkpoints() < 2 && campaign.alive(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  REQUIRE(campaign.alive());
  REQUIRE(flowing_checkpoints() >= 2);
  ::kill(campaign.pid(), SIGTERM);
  REQUIRE(campaign.wait() == 128 + SIGTERM);

  std::vector<std::string> left;
  for (const auto& e : fs::directory_iterator(c.results / "carry"))
    left.push_back(e.path().filename().string());
  std::size_t carried = 0;
  const storage::RunStore first(store);
  for (const auto& p : c.points) {
    INFO(p.label);
    for (const auto& name : left) REQUIRE_FALSE(name.starts_with(".tmp-"));
    if (!first.has_run(p.point.run_id) || !first.status(p.point.run_id).latest_checkpoint)
      continue;  // stopped while settling: nothing to carry yet
    const auto stopped_at = first.status(p.point.run_id).latest_checkpoint->step;
    // The bundle holds the checkpoint the run stopped at: a fresh store continues from it.
    const fs::path bundle = provenance::carry_bundle(c, p);
    REQUIRE(fs::exists(bundle));
    const fs::path fresh = dir.path() / ("fresh-" + p.label);
    chute_ok({"import", bundle.string(), "--store", fresh.string()});
    REQUIRE(storage::RunStore(fresh).status(p.point.run_id).latest_checkpoint->step == stopped_at);
    ++carried;
  }
  REQUIRE(carried >= 2);
}
