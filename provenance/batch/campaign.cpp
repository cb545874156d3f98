#include "provenance/batch/campaign.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include <toml++/toml.h>

#include "experiments/chute_pile.hpp"
#include "provenance/manifest/canonical.hpp"
#include "provenance/manifest/keys.hpp"
#include "provenance/manifest/manifest_adapters.hpp"
#include "provenance/run/bundle.hpp"
#include "provenance/run/run_driver.hpp"
#include "provenance/run/run_pace.hpp"
#include "provenance/run/run_schedule.hpp"
#include "provenance/run/run_summary.hpp"
#include "storage/atomic_file.hpp"
#include "storage/event_log.hpp"
#include "storage/flow_start.hpp"
#include "storage/posix_io.hpp"
#include "storage/profiles_integrity.hpp"

namespace chute::provenance {
namespace fs = std::filesystem;

namespace {

constexpr const char* kTopKeys[] = {"name",     "description", "results", "grid",
                                    "manifest", "per_alpha",   "variants"};

[[noreturn]] void bad(const fs::path& file, const std::string& key, const std::string& what) {
  throw ManifestError(file.string() + ": " + key + ": " + what);
}

std::vector<double> number_list(const toml::table& grid, const fs::path& file,
                                const std::string& key) {
  const toml::array* a = grid[key].as_array();
  if (!a || a->empty()) bad(file, "grid." + key, "expected a non-empty array of numbers");
  std::vector<double> values;
  for (const auto& v : *a) {
    const auto x = v.value<double>();
    if (!x || !std::isfinite(*x)) bad(file, "grid." + key, "expected an array of numbers");
    values.push_back(*x);
  }
  return values;
}

// "8" -> 8.0 for the per_alpha keys; nullopt if the key is not a number.
std::optional<double> alpha_key(const std::string& key) {
  return parse_float(key);
}

// Merges `patch` into `base`, tables recursively, other values replaced.
void merge(toml::table& base, const toml::table& patch) {
  for (const auto& [key, value] : patch) {
    if (const auto* sub = value.as_table(); sub && base[key].as_table())
      merge(*base[key].as_table(), *sub);
    else
      base.insert_or_assign(key, value);
  }
}

std::string point_label(double alpha, double fc) {
  return "a" + format_float(alpha) + "-fc" + format_float(fc);
}

std::string read_text(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw ManifestError(file.string() + ": cannot open the campaign file");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_text(const fs::path& file, const std::string& text) {
  fs::create_directories(file.parent_path());
  storage::TempFile temp(file.parent_path());
  storage::write_all(temp.fd(), text.data(), text.size(), temp.path());
  temp.commit(file, 0644);
}

std::string read_if_exists(const fs::path& file) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) return {};
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// A syntax error is reported as FILE:LINE:COLUMN: what it is.
toml::table parse_toml(const std::string& text, const fs::path& file) {
  try {
    return toml::parse(text, file.string());
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    throw ManifestError(file.string() + ":" + std::to_string(b.line) + ":" +
                        std::to_string(b.column) + ": " + std::string(e.description()));
  }
}

// A misspelt top-level key is an error, not a silently ignored table.
void check_top_keys(const toml::table& doc, const fs::path& file) {
  for (const auto& [key, value] : doc) {
    bool known = false;
    for (const char* k : kTopKeys) known = known || key.str() == k;
    if (!known)
      bad(file, std::string(key.str()),
          "unknown key (expected name, description, results, grid, manifest, per_alpha, "
          "variants)");
  }
}

struct Grid {
  std::vector<double> alphas;
  std::vector<double> fcs;  // coarse_mass_fraction
};

// [grid]: the alpha and coarse_mass_fraction lists, and no other key.
Grid read_grid(const toml::table& doc, const fs::path& file) {
  const toml::table* grid = doc["grid"].as_table();
  if (!grid) bad(file, "grid", "expected a table with alpha and coarse_mass_fraction arrays");
  for (const auto& [key, value] : *grid)
    if (key.str() != "alpha" && key.str() != "coarse_mass_fraction")
      bad(file, "grid." + std::string(key.str()),
          "unknown key (expected alpha, coarse_mass_fraction)");
  Grid g;
  g.alphas = number_list(*grid, file, "alpha");
  g.fcs = number_list(*grid, file, "coarse_mass_fraction");
  return g;
}

// The per_alpha tables, each with its alpha (one of the grid's), in the file's order.
std::vector<std::pair<double, const toml::table*>> per_alpha_patches(
    const toml::table& doc, const fs::path& file, const std::vector<double>& alphas) {
  std::vector<std::pair<double, const toml::table*>> per_alpha;
  if (const auto* pa = doc["per_alpha"].as_table()) {
    for (const auto& [key, value] : *pa) {
      const auto a = alpha_key(std::string(key.str()));
      if (!a || !value.as_table())
        bad(file, "per_alpha." + std::string(key.str()),
            "expected a table named by an alpha value, e.g. [per_alpha.\"8\".geometry]");
      bool in_grid = false;
      for (double x : alphas) in_grid = in_grid || x == *a;
      if (!in_grid) bad(file, "per_alpha." + std::string(key.str()), "alpha not in grid.alpha");
      per_alpha.emplace_back(*a, value.as_table());
    }
  } else if (doc.contains("per_alpha")) {
    bad(file, "per_alpha", "expected a table");
  }
  return per_alpha;
}

// The variants tables, in name order (as TOML tables iterate): a name (part of each point's label
// and file names, so letters, digits, '-' and '_') and a manifest patch. None: one unnamed variant.
struct Variant {
  std::string name;
  const toml::table* patch = nullptr;
};

std::vector<Variant> read_variants(const toml::table& doc, const fs::path& file) {
  if (!doc.contains("variants")) return {Variant{}};
  const toml::table* vs = doc["variants"].as_table();
  if (!vs || vs->empty())
    bad(file, "variants", "expected tables of manifest keys, e.g. [variants.mixed.initial]");
  std::vector<Variant> out;
  for (const auto& [key, value] : *vs) {
    const std::string name(key.str());
    const bool plain = !name.empty() && std::all_of(name.begin(), name.end(), [](char ch) {
      return std::isalnum(static_cast<unsigned char>(ch)) || ch == '-' || ch == '_';
    });
    if (!plain) bad(file, "variants." + name, "expected a name of letters, digits, '-' and '_'");
    if (!value.as_table())
      bad(file, "variants." + name,
          "expected a table of manifest keys, e.g. [variants." + name + ".initial]");
    out.push_back({name, value.as_table()});
  }
  return out;
}

// One point: the manifest with its alpha's tables and then its variant's merged over it and
// the point's alpha and f_c set, validated, with its run id and its budget (mobile
// particles and steps).
CampaignPoint plan_point(const toml::table& manifest,
                         const std::vector<std::pair<double, const toml::table*>>& per_alpha,
                         const Variant& variant, double alpha, double fc, const fs::path& file) {
  toml::table point = manifest;
  for (const auto& [a, patch] : per_alpha)
    if (a == alpha) merge(point, *patch);
  if (variant.patch) merge(point, *variant.patch);
  if (!point.contains("particles")) point.insert("particles", toml::table{});
  if (!point["particles"].as_table()) bad(file, "manifest.particles", "expected a table");
  point["particles"].as_table()->insert_or_assign("alpha", alpha);
  point["particles"].as_table()->insert_or_assign("coarse_mass_fraction", fc);
  std::ostringstream point_text;
  point_text << point;
  CampaignPoint cp;
  cp.label = point_label(alpha, fc) + (variant.name.empty() ? "" : "-" + variant.name);
  cp.variant = variant.name;
  cp.point.alpha = alpha;
  cp.point.coarse_mass_fraction = fc;
  cp.point.manifest = parse_manifest(point_text.str(), file.string() + " (point " + cp.label + ")");
  if (!cp.point.manifest.initial.lammps_data.empty())
    bad(file, "manifest.initial.lammps_data",
        "a campaign varies alpha and f_c, which a data-file start fixes");
  cp.point.run_id = manifest_run_id(cp.point.manifest);
  const auto blocks = experiments::block_counts(pile_spec(cp.point.manifest));
  cp.mobile_particles = blocks.fine + blocks.coarse;
  cp.coarse_particles = blocks.coarse;
  const auto& run = cp.point.manifest.run;
  cp.steps =
      static_cast<std::uint64_t>(std::llround((run.settle_max_time + run.duration) / run.dt));
  return cp;
}

}  // namespace

// The canonical text records this point's parameters (whatever build ran it; not a fork).
bool records_point(const std::string& canonical, const CampaignPoint& p) {
  try {
    const CanonicalRecord r = parse_canonical(canonical, "run record");
    return !r.fork && parameters_text(r.manifest) == parameters_text(p.point.manifest);
  } catch (const std::exception&) {
    return false;
  }
}

std::optional<storage::RunStatus> published_status(const Campaign& c, const CampaignPoint& p) {
  const fs::path log_path = published_folder(c, p) / "events.log";
  std::error_code ec;
  if (!fs::is_regular_file(log_path, ec)) return std::nullopt;
  const std::string log = storage::read_whole_file(log_path);
  storage::RunStatus s = storage::fold(storage::parse_event_log(log, log_path).events);
  if (!s.finished || !records_point(s.manifest, p)) return std::nullopt;
  return s;
}

fs::path find_campaign(const std::string& name) {
  std::error_code ec;
  if (fs::is_regular_file(name, ec)) return name;
  const fs::path in_tree = fs::path("experiments") / "campaigns" / (name + ".toml");
  if (fs::is_regular_file(in_tree, ec)) return in_tree;
  throw ManifestError("campaign \"" + name + "\": no such file, and no " + in_tree.string() +
                      " under the current folder (run from the repository root, or give the "
                      "campaign file's path)");
}

Campaign load_campaign(const fs::path& file) {
  const toml::table doc = parse_toml(read_text(file), file);
  check_top_keys(doc, file);
  Campaign c;
  c.file = file;
  const auto name = doc["name"].value<std::string>();
  if (!name || name->empty()) bad(file, "name", "expected a non-empty string");
  c.name = *name;
  const auto results = doc["results"].value<std::string>();
  if (!results || results->empty())
    bad(file, "results", "expected a folder, relative to the campaign file");
  c.results = (file.parent_path() / *results).lexically_normal();
  const Grid grid = read_grid(doc, file);
  const toml::table* manifest = doc["manifest"].as_table();
  if (!manifest) bad(file, "manifest", "expected a table: the manifest every point starts from");
  const auto per_alpha = per_alpha_patches(doc, file, grid.alphas);

  const auto variants = read_variants(doc, file);

  std::set<std::string> ids;
  for (double alpha : grid.alphas) {
    for (double fc : grid.fcs) {
      for (const auto& variant : variants) {
        CampaignPoint cp = plan_point(*manifest, per_alpha, variant, alpha, fc, file);
        if (!ids.insert(cp.point.run_id).second)
          bad(file, variant.name.empty() ? "grid" : "variants",
              "point " + cp.label + " appears twice (the same manifest as another point)");
        c.points.push_back(std::move(cp));
      }
    }
  }
  return c;
}

std::vector<SweepPoint> execution_order(const Campaign& c) {
  std::vector<const CampaignPoint*> order;
  for (const auto& p : c.points)
    if (!published_status(c, p)) order.push_back(&p);
  std::stable_sort(order.begin(), order.end(), [](const auto* a, const auto* b) {
    return a->particle_steps_left() < b->particle_steps_left();
  });
  std::vector<SweepPoint> points;
  for (const auto* p : order) points.push_back(p->point);
  return points;
}

fs::path carry_bundle(const Campaign& c, const CampaignPoint& p) {
  return c.results / "carry" / (p.label + ".bundle");
}

fs::path published_folder(const Campaign& c, const CampaignPoint& p) {
  return c.results / "points" / p.label;
}

namespace {

std::uint64_t steps_left(const storage::RunStatus& s, const CampaignPoint& p) {
  if (s.finished) return 0;
  const std::uint64_t end =
      s.flow_start_step ? RunSchedule(p.point.manifest, *s.flow_start_step).end_step : p.steps;
  return end > s.last_step ? end - s.last_step : 0;
}

}  // namespace

void bind_recorded_runs(const storage::RunStore& store, Campaign& c) {
  std::vector<std::pair<std::string, storage::RunStatus>> runs;
  for (const auto& id : store.list_runs()) {
    try {
      runs.emplace_back(id, store.status(id));
    } catch (const std::exception&) {
      // A damaged run is not a point's record; `chute ls` reports it.
    }
  }
  for (auto& p : c.points) {
    if (const auto published = published_status(c, p)) {
      p.point.run_id = published->run_id;
      p.steps_left = 0;
      continue;
    }
    // A finished run first, else the one that got furthest.
    const storage::RunStatus* best = nullptr;
    for (const auto& [id, s] : runs) {
      if (!records_point(s.manifest, p)) continue;
      if (!best || (s.finished && !best->finished) ||
          (s.finished == best->finished && s.last_step > best->last_step))
        best = &s;
    }
    if (best) {
      p.point.run_id = best->run_id;
      p.steps_left = steps_left(*best, p);
    }
  }
}

std::vector<std::string> import_carried(storage::RunStore& store, Campaign& c) {
  bind_recorded_runs(store, c);
  std::vector<std::string> imported;
  for (const auto& p : c.points) {
    const fs::path bundle = carry_bundle(c, p);
    std::error_code ec;
    if (store.has_run(p.point.run_id) || published_status(c, p) || !fs::is_regular_file(bundle, ec))
      continue;
    const ImportResult r = import_bundle(store, bundle);
    if (!records_point(store.status(r.run_id).manifest, p))
      throw storage::CorruptDataError(bundle.string() + ": run " + r.run_id +
                                      " is not a run of point " + p.label +
                                      " (its parameters differ from the campaign file's)");
    imported.push_back(p.label);
  }
  bind_recorded_runs(store, c);
  return imported;
}

std::vector<std::string> publish_points(const storage::RunStore& store, const Campaign& c) {
  std::vector<std::string> changes;
  for (const auto& p : c.points) {
    const std::string& id = p.point.run_id;
    if (!store.has_run(id)) continue;
    const storage::RunStatus s = store.status(id);
    const fs::path folder = published_folder(c, p);
    const fs::path carried = carry_bundle(c, p);
    std::error_code ec;
    if (s.finished) {
      // The record `chute reproduce FOLDER` verifies: the log's intact prefix, byte for byte,
      // the canonical manifest it holds, and the profiles it hashes (the numbers behind the
      // figures, so a report on another machine needs no store).
      std::string log = storage::read_whole_file(store.events_path(id));
      log.resize(storage::parse_event_log(log, store.events_path(id)).valid_bytes);
      if (read_if_exists(folder / "events.log") != log ||
          read_if_exists(folder / "manifest.toml") != s.manifest ||
          !fs::is_regular_file(folder / "profiles.h5", ec)) {
        storage::verify_run_profiles(store.profiles_path(id), s);
        write_text(folder / "profiles.h5", storage::read_whole_file(store.profiles_path(id)));
        write_text(folder / "manifest.toml", s.manifest);
        write_text(folder / "events.log", log);
        changes.push_back(p.label + ": finished; published " + folder.string());
      }
      if (fs::remove(carried, ec)) changes.push_back(p.label + ": carried bundle removed");
      continue;
    }
    if (!s.latest_checkpoint) continue;
    // Bundles hold no timestamps: exporting the same checkpoint again gives the same bytes,
    // so an unchanged point leaves the repository unchanged.
    const std::string before = read_if_exists(carried);
    fs::create_directories(carried.parent_path());
    ExportOptions o;
    o.checkpoints = BundleCheckpoints::latest;
    o.stop_on_request = false;  // a campaign stopped by SIGTERM carries its points all the same
    ExportResult r;
    try {
      r = export_bundle(store, id, carried, o);
    } catch (const storage::RunLockedError&) {
      // Being run (by `campaign run`, or a run started by hand): carried when it stops.
      changes.push_back(p.label + ": running; carried when it stops");
      continue;
    }
    if (read_if_exists(carried) != before)
      changes.push_back(p.label + ": carried bundle at step " +
                        std::to_string(s.latest_checkpoint->step) + " (" +
                        std::to_string(r.bytes / 1024) + " KiB)");
  }
  return changes;
}

std::vector<CampaignRow> campaign_rows(const storage::RunStore& store, const Campaign& c) {
  std::vector<CampaignRow> rows;
  for (const auto& p : c.points) {
    CampaignRow row;
    row.label = p.label;
    row.variant = p.variant;
    row.alpha = p.point.alpha;
    row.coarse_mass_fraction = p.point.coarse_mass_fraction;
    row.run_id = p.point.run_id;
    row.duration = p.point.manifest.run.duration;
    row.normalizable = p.point.manifest.initial.layout == "stacked";
    row.steady = "-";
    std::error_code ec;
    // A point finished elsewhere is read from its published record; one not in the store
    // otherwise is carried (its bundle waits for `campaign run`) or not started.
    std::optional<storage::RunStatus> status;
    fs::path profiles;
    if (store.has_run(row.run_id)) {
      status = store.status(row.run_id);
      profiles = store.profiles_path(row.run_id);
      if (!status->finished) {
        row.steps_per_second = recent_steps_per_second(store.read_events(row.run_id).events);
        const double left = static_cast<double>(p.steps_left.value_or(p.steps));
        if (row.steps_per_second > 0.0) row.hours_left = left / row.steps_per_second / 3600.0;
      }
    } else if ((status = published_status(c, p))) {
      profiles = published_folder(c, p) / "profiles.h5";
    } else {
      row.state = fs::is_regular_file(carry_bundle(c, p), ec) ? "carried" : "not started";
      rows.push_back(row);
      continue;
    }
    const storage::RunStatus& s = *status;
    row.profiles = profiles;
    row.state = run_state(s);
    if (const auto start = storage::recorded_flow_start(store, s); start && s.last_step >= *start)
      row.flow_time = static_cast<double>(s.last_step - *start) * p.point.manifest.run.dt;
    if (!s.checkpoints.empty()) {
      const RunResults r = read_run_results(profiles, s);
      row.index_final = r.index_final;
      row.index_final_raw = r.index_final_raw;
      row.index_window_mean = r.index_window_mean;
      row.index_window_mean_raw = r.index_window_mean_raw;
      row.index_window_error = r.index_window_error;
      row.index_window_error_raw = r.index_window_error_raw;
      row.steady = r.steady;
      row.bursts = r.bursts.value_or(0);
      row.flow_height = r.flow_height;
    }
    rows.push_back(row);
  }
  return rows;
}

std::string summary_csv(const std::vector<CampaignRow>& rows) {
  auto num = [](double v) { return std::isfinite(v) ? format_float(v) : std::string(); };
  // Flow times are step counts times dt: 6 digits, not the product's rounding noise.
  auto time = [](double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return std::string(buf);
  };
  // A campaign with variants gets a last column naming each row's; one without has none.
  // New columns go at the end (before `variant`: the window means' errors came last), so
  // the older ones keep their places.
  const bool variants =
      std::any_of(rows.begin(), rows.end(), [](const auto& r) { return !r.variant.empty(); });
  std::string out =
      "alpha,f_c,run_id,state,flow_time,duration,index_final,index_window_mean,index_final_raw,"
      "index_window_mean_raw,steady,bursts,flow_height,index_window_error,index_window_error_raw" +
      std::string(variants ? ",variant" : "") + "\n";
  for (const auto& r : rows)
    out += format_float(r.alpha) + "," + format_float(r.coarse_mass_fraction) + "," + r.run_id +
           "," + r.state + "," + time(r.flow_time) + "," + time(r.duration) + "," +
           num(r.index_final) + "," + num(r.index_window_mean) + "," + num(r.index_final_raw) +
           "," + num(r.index_window_mean_raw) + "," + r.steady + "," + std::to_string(r.bursts) +
           "," + num(r.flow_height) + "," + num(r.index_window_error) + "," +
           num(r.index_window_error_raw) + (variants ? "," + r.variant : std::string()) + "\n";
  return out;
}

std::vector<FcStar> fc_star(const std::vector<CampaignRow>& rows) {
  std::vector<FcStar> out;
  for (const auto& r : rows) {
    bool seen = false;
    for (const auto& f : out) seen = seen || f.alpha == r.alpha;
    if (seen) continue;
    std::vector<std::pair<double, double>> curve;  // (f_c, index), by f_c
    for (const auto& q : rows) {
      if (q.alpha != r.alpha || !q.normalizable) continue;
      const double s = std::isfinite(q.index_window_mean) ? q.index_window_mean : q.index_final;
      if (std::isfinite(s)) curve.emplace_back(q.coarse_mass_fraction, s);
    }
    std::sort(curve.begin(), curve.end());
    FcStar f;
    f.alpha = r.alpha;
    f.points = curve.size();
    if (!curve.empty()) {
      f.lowest = curve.front().first;
      f.highest = curve.back().first;
    }
    for (std::size_t k = 0; k + 1 < curve.size(); ++k) {
      const auto [f0, s0] = curve[k];
      const auto [f1, s1] = curve[k + 1];
      if (s0 < 0.0 && s1 >= 0.0) {
        f.value = f0 + (f1 - f0) * (0.0 - s0) / (s1 - s0);
        break;
      }
    }
    if (!std::isfinite(f.value) && !curve.empty()) {
      bool all_usual = true, all_reverse = true;
      for (const auto& [fc, s] : curve) {
        all_usual = all_usual && s >= 0.0;
        all_reverse = all_reverse && s < 0.0;
      }
      f.below_grid = all_usual;
      f.above_grid = all_reverse;
    }
    out.push_back(f);
  }
  return out;
}

}  // namespace chute::provenance
