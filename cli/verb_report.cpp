// chute report [-o DIR] [--campaign NAME]... [--compare A,B]...: a static HTML view of the
// store in DIR (default ./chute-report): an index of the runs (sortable, filterable), a
// page per run (manifest, timeline, digests, lineage, figures, the commands to reproduce,
// fork or export it), the fork trees and ensembles, the campaigns with a run here, and a
// compare page. The folder is self-contained (no network: open index.html as a file).
// Regenerating it writes only what changed, and rereads a run only if its log grew
// (cli/report_cache.hpp). It never writes into the store.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

#include "cli/output_path.hpp"
#include "cli/python_script.hpp"
#include "cli/report_assets.hpp"
#include "cli/report_cache.hpp"
#include "cli/report_pages.hpp"
#include "cli/report_site.hpp"
#include "cli/store_option.hpp"
#include "cli/verbs.hpp"
#include "provenance/manifest/build_info.hpp"
#include "provenance/manifest/keys.hpp"
#include "provenance/run/diff.hpp"
#include "provenance/run/run_driver.hpp"
#include "provenance/run/scratch_dir.hpp"

namespace chute::cli {

namespace {

namespace fs = std::filesystem;
using report::Model;
using report::RunEntry;

struct ReportOptions {
  std::optional<std::string> store;
  std::string output = "chute-report";
  std::vector<std::string> campaigns;
  std::vector<std::string> compare;
};

std::string file_signature(const fs::path& p) {
  std::error_code ec;
  const auto size = fs::file_size(p, ec);
  if (ec) return "-";
  const auto time = fs::last_write_time(p, ec).time_since_epoch().count();
  return std::to_string(size) + ":" + std::to_string(time);
}

std::vector<fs::path> pngs_in(const fs::path& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return out;
  for (const auto& f : fs::directory_iterator(dir, ec))
    if (f.is_regular_file() && f.path().extension() == ".png") out.push_back(f.path());
  std::sort(out.begin(), out.end());
  return out;
}

// A run's listing row and manifest keys: from the cache while its log and profiles (and
// the build reading them) have not changed, else read and cached again.
RunEntry read_entry(const storage::RunStore& store, const std::string& id, const fs::path& cache) {
  const fs::path dir = store.run_directory(id);
  const auto& code = provenance::build_info();
  const std::string key = file_signature(dir / "events.log") + "/" +
                          file_signature(store.profiles_path(id)) + "/" + code.commit +
                          (code.dirty ? "-dirty" : "");
  if (auto cached = report::load_cached(cache / id, key)) return *cached;
  RunEntry e;
  e.summary = provenance::summarize_run(store, id, provenance::ReadResults::of_every_run);
  if (e.summary.state != "damaged") {
    const storage::RunStatus s = store.status(id);
    e.manifest = s.manifest;
    const provenance::Manifest m = provenance::recorded_manifest(s);
    for (const auto& k : provenance::manifest_keys())
      e.keys.emplace_back(std::string(k.key),
                          provenance::toml_literal(provenance::get_value(m, k.key)));
  }
  report::save_cached(cache / id, key, e);
  return e;
}

// Each run's page and figures, rewritten only when what it shows changed.
void write_run_pages(const storage::RunStore& store, Model& m, report::Site& site) {
  const fs::path cache = site.root() / ".cache";
  for (auto& [id, e] : m.runs) {
    const std::string page = "runs/" + id + ".html";
    // The page also depends on the code that draws it: another build redraws every page.
    const auto& code = provenance::build_info();
    std::string key = file_signature(store.run_directory(id) / "events.log") + "|" + m.store + "|" +
                      code.commit + (code.dirty ? "-dirty" : "");
    for (const auto& png : pngs_in(store.run_directory(id) / "plots")) {
      e.figures.push_back("runs/" + id + "/" + png.filename().string());
      site.copy(png, e.figures.back());
      key += "|" + png.filename().string() + ":" + file_signature(png);
    }
    for (const auto& c : e.children) key += "|" + c;
    const auto previous = report::load_cached(cache / (id + ".page"), key);
    if (previous && site.exists(page)) {
      site.skip();
      continue;
    }
    if (e.summary.state != "damaged") e.events = store.read_events(id).events;
    site.write(page, report::run_page(m, e));
    e.events.clear();
    RunEntry marker;
    marker.summary.run_id = id;
    report::save_cached(cache / (id + ".page"), key, marker);
  }
}

void add_campaigns(const storage::RunStore& store, const ReportOptions& o, Model& m,
                   report::Site& site) {
  std::vector<fs::path> files;
  for (const auto& name : o.campaigns) files.push_back(provenance::find_campaign(name));
  std::error_code ec;
  const bool scan = o.campaigns.empty() && fs::is_directory("experiments/campaigns", ec);
  if (scan)
    for (const auto& f : fs::directory_iterator("experiments/campaigns", ec))
      if (f.path().extension() == ".toml") files.push_back(f.path());
  std::sort(files.begin(), files.end());
  for (const auto& file : files) {
    provenance::Campaign c = provenance::load_campaign(file);
    provenance::bind_recorded_runs(store, c);
    report::CampaignEntry entry;
    entry.name = c.name;
    entry.file = file;
    entry.rows = provenance::campaign_rows(store, c);
    const bool any_here = std::any_of(entry.rows.begin(), entry.rows.end(),
                                      [&](const auto& r) { return m.runs.count(r.run_id) > 0; });
    if (scan && !any_here) continue;  // another study's file
    entry.fc_star = provenance::fc_star(entry.rows);
    entry.summary_csv = provenance::summary_csv(entry.rows);
    for (const auto& png : pngs_in(c.results)) {
      entry.figures.push_back("campaigns/" + c.name + "/" + png.filename().string());
      site.copy(png, entry.figures.back());
    }
    site.write("campaigns/" + c.name + ".html", report::campaign_page(m, entry));
    m.campaigns.push_back(std::move(entry));
  }
}

void add_pairs(const storage::RunStore& store, const ReportOptions& o, Model& m,
               report::Site& site) {
  for (const auto& pair : o.compare) {
    const auto comma = pair.find(',');
    if (comma == std::string::npos)
      throw std::invalid_argument("--compare \"" + pair + "\": expected two runs as A,B");
    const std::string a = store.resolve_run(pair.substr(0, comma));
    const std::string b = store.resolve_run(pair.substr(comma + 1));
    const auto diff = provenance::diff_runs(
        store, a, b, provenance::parse_field_list("phi_c,phi,vx"), std::nullopt);
    const std::string name = a.substr(0, 12) + "-" + b.substr(0, 12);
    provenance::ScratchDir scratch("report");
    const fs::path data = scratch.path() / "diff.json", png = scratch.path() / "diff.png";
    provenance::write_diff_json(diff, data);
    std::fflush(stdout);
    std::string figure;
    if (run_python_script("chute report", "chute_diff_plot.py",
                          {data.string(), "-o", png.string()}) == 0) {
      figure = "compare/" + name + ".png";
      // Drawn anew each time: written only if its bytes differ (matplotlib's are stable).
      std::ifstream in(png, std::ios::binary);
      site.write(figure, std::string(std::istreambuf_iterator<char>(in), {}));
    }
    site.write("compare/" + name + ".html",
               report::pair_page(m.runs.at(a), m.runs.at(b), diff, figure));
    m.pairs.push_back(name);
  }
  // Pairs drawn by earlier reports stay listed: their pages are still in the folder.
  std::error_code ec;
  if (fs::is_directory(site.root() / "compare", ec))
    for (const auto& f : fs::directory_iterator(site.root() / "compare", ec))
      if (f.path().extension() == ".html" &&
          std::find(m.pairs.begin(), m.pairs.end(), f.path().stem().string()) == m.pairs.end())
        m.pairs.push_back(f.path().stem().string());
  std::sort(m.pairs.begin(), m.pairs.end());
}

int write_report(const ReportOptions& o) {
  refuse_output_inside_store(o.output, o.store);
  const storage::RunStore store = open_store(o.store);
  std::error_code ec;
  if (!fs::is_directory(store.root(), ec))
    throw std::invalid_argument("no store at " + store.root().string() +
                                " (no such folder; check --store or $CHUTE_STORE)");
  report::Site site(o.output);
  Model m;
  m.store = o.store.value_or(store.root().string());
  const auto ids = store.list_runs();
  for (std::size_t k = 0; k < ids.size(); ++k) {
    m.runs[ids[k]] = read_entry(store, ids[k], site.root() / ".cache");
    if (ids.size() >= 200 && (k + 1) % 200 == 0)
      std::fprintf(stderr, "read %zu of %zu runs\n", k + 1, ids.size());
  }
  for (const auto& [id, e] : m.runs)
    if (e.summary.fork && m.runs.count(e.summary.fork->parent_run_id))
      m.runs[e.summary.fork->parent_run_id].children.push_back(id);
  site.write("assets/report.css", report::kStyleSheet);
  site.write("assets/report.js", report::kScript);
  add_pairs(store, o, m, site);
  write_run_pages(store, m, site);
  add_campaigns(store, o, m, site);
  site.write("index.html", report::index_page(m));
  site.write("lineage.html", report::lineage_page(m));
  site.write("campaigns.html", report::campaigns_page(m));
  site.write("compare.html", report::compare_page(m));
  std::printf("report of %zu runs in %s: %zu files written, %zu unchanged or up to date; open %s\n",
              m.runs.size(), o.output.c_str(), site.written(), site.unchanged() + site.skipped(),
              (fs::path(o.output) / "index.html").c_str());
  return 0;
}

}  // namespace

void register_report(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "report", "Write a static HTML view of the store: runs, lineage, campaigns, comparisons");
  auto o = std::make_shared<ReportOptions>();
  cmd->add_option("-o,--output", o->output, "Folder to write (default ./chute-report)");
  cmd->add_option("--campaign", o->campaigns,
                  "Campaign to include (NAME or file; repeatable; default: every "
                  "experiments/campaigns/*.toml with a run in the store)");
  cmd->add_option("--compare", o->compare,
                  "Two runs A,B whose profiles to compare ahead (chute diff; repeatable)");
  add_store_option(cmd, o->store);
  cmd->callback([o] { set_exit_code(write_report(*o)); });
}

}  // namespace chute::cli
