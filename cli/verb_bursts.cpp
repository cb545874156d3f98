// chute bursts RUN: the burst catalogue of a run (experiments/burst_catalogue.hpp): per
// burst its start, peak and end, peak over baseline kinetic energy, swelling, the layers'
// order before, at the peak and after, recovery time, onset height and the checkpoint
// before it; then the waiting-time statistics. --csv / --json print the catalogue for
// scripts; --plot draws kinetic energy, H and the order against time with the bursts
// shaded (and the waiting-time histogram from three bursts on). `chute replay RUN --burst
// K` re-simulates burst K of this list.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include "cli/json_text.hpp"
#include "cli/output_path.hpp"
#include "cli/python_script.hpp"
#include "cli/store_option.hpp"
#include "cli/verbs.hpp"
#include "provenance/run/run_bursts.hpp"
#include "provenance/run/scratch_dir.hpp"
#include "storage/profiles_h5.hpp"

namespace chute::cli {

namespace {

struct BurstsOptions {
  std::string run;
  std::optional<std::string> store;
  std::optional<double> ke_factor, release, baseline, skip_until, swell, reference, order_drop;
  bool csv = false, json = false, plot = false;
  std::string output;
};

std::string num(double v) {
  if (!std::isfinite(v)) return "";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string csv(const experiments::BurstCatalogue& c) {
  std::string out =
      "burst,start_time,start_step,peak_time,peak_step,end_time,end_step,peak_over_baseline,"
      "swelling,order_before,order_peak,order_after,recovery_time,onset_height,"
      "checkpoint_step,checkpoint_time\n";
  for (std::size_t k = 0; k < c.bursts.size(); ++k) {
    const auto& e = c.bursts[k];
    const auto& b = e.burst;
    out += std::to_string(k + 1) + "," + num(b.start_time) + "," + std::to_string(b.start_step) +
           "," + num(b.peak_time) + "," + std::to_string(b.peak_step) + "," + num(b.end_time) +
           "," + std::to_string(b.end_step) + "," + num(e.peak_over_baseline) + "," +
           num(e.swelling) + "," + num(e.order_before) + "," + num(e.order_peak) + "," +
           num(e.order_after) + "," + num(e.recovery_time) + "," + num(e.onset_height) + "," +
           (e.checkpoint_step ? std::to_string(*e.checkpoint_step) : "") + "," +
           num(e.checkpoint_time) + "\n";
  }
  return out;
}

// The catalogue, its statistics and (for the figure) the series it was found in.
std::string json(const std::string& id, const experiments::BurstCatalogue& c,
                 const std::vector<experiments::KineticEnergySample>& energy,
                 const std::vector<double>& height_time, const std::vector<double>& height,
                 bool series) {
  std::string out = "{\"run\":\"" + id + "\",\"bursts\":" +
                    json_array(c.bursts, [](const experiments::CataloguedBurst& e) {
                      const auto& b = e.burst;
                      return "{\"start_time\":" + json_number(b.start_time) +
                             ",\"start_step\":" + std::to_string(b.start_step) +
                             ",\"peak_time\":" + json_number(b.peak_time) +
                             ",\"peak_step\":" + std::to_string(b.peak_step) +
                             ",\"end_time\":" + json_number(b.end_time) +
                             ",\"end_step\":" + std::to_string(b.end_step) +
                             ",\"peak_over_baseline\":" + json_number(e.peak_over_baseline) +
                             ",\"swelling\":" + json_number(e.swelling) +
                             ",\"order_before\":" + json_number(e.order_before) +
                             ",\"order_peak\":" + json_number(e.order_peak) +
                             ",\"order_after\":" + json_number(e.order_after) +
                             ",\"recovery_time\":" + json_number(e.recovery_time) +
                             ",\"onset_height\":" + json_number(e.onset_height) +
                             ",\"checkpoint_step\":" +
                             (e.checkpoint_step ? std::to_string(*e.checkpoint_step) : "null") +
                             ",\"checkpoint_time\":" + json_number(e.checkpoint_time) + "}";
                    });
  const auto& s = c.statistics;
  out += ",\"statistics\":{\"count\":" + std::to_string(s.count) + ",\"waiting_times\":" +
         json_array(s.waiting_times, json_number) + ",\"mean_wait\":" + json_number(s.mean_wait) +
         ",\"cv\":" + json_number(s.cv) + "}";
  if (series) {
    out += ",\"energy\":{\"time\":" +
           json_array(energy, [](const auto& e) { return json_number(e.time); }) + ",\"total\":" +
           json_array(energy, [](const auto& e) { return json_number(e.total()); }) + "}";
    out += ",\"height\":{\"time\":" + json_array(height_time, json_number) +
           ",\"H\":" + json_array(height, json_number) + "}";
    out += ",\"order\":{\"time\":" + json_array(c.order_time, json_number) +
           ",\"order\":" + json_array(c.order, json_number) + "}";
  }
  return out + "}\n";
}

void print_table(const std::string& id, const experiments::BurstCatalogue& c) {
  std::printf("run %s: %zu burst%s\n", id.c_str(), c.bursts.size(), c.bursts.size() == 1 ? "" : "s");
  if (!c.bursts.empty())
    std::printf("%3s %9s %9s %9s %8s %7s %8s %8s %8s %8s %8s %10s\n", "K", "start", "peak", "end",
                "KE/base", "dH", "order <", "order ^", "order >", "recover", "onset z",
                "checkpoint");
  for (std::size_t k = 0; k < c.bursts.size(); ++k) {
    const auto& e = c.bursts[k];
    const auto& b = e.burst;
    std::printf("%3zu %9.5g %9.5g %9.5g %8.3g %7.3g %8.3g %8.3g %8.3g %8.3g %8s %10s\n", k + 1,
                b.start_time, b.peak_time, b.end_time, e.peak_over_baseline, e.swelling,
                e.order_before, e.order_peak, e.order_after, e.recovery_time,
                num(e.onset_height).c_str(),
                e.checkpoint_step ? num(e.checkpoint_time).c_str() : "-");
  }
  const auto& s = c.statistics;
  if (s.count >= 2)
    std::printf("waiting times: mean %s, CV %s (periodic ~0, Poisson ~1)%s\n",
                num(s.mean_wait).c_str(), std::isfinite(s.cv) ? num(s.cv).c_str() : "-",
                s.count < 3 ? "; a CV needs three bursts" : "");
}

int bursts(const BurstsOptions& o) {
  if (o.csv && o.json) throw std::invalid_argument("--csv and --json: give one");
  if (o.plot && !o.output.empty()) refuse_output_inside_store(o.output, o.store);
  storage::RunStore store = open_store(o.store);
  const std::string id = store.resolve_run(o.run);
  experiments::CatalogueOptions c = provenance::catalogue_options(store, id);
  if (o.ke_factor) c.energy.factor = *o.ke_factor;
  if (o.release) c.energy.release_factor = *o.release;
  if (o.baseline) c.energy.baseline_window = *o.baseline;
  if (o.skip_until) c.energy.skip_until = *o.skip_until;
  if (o.swell) c.swell = *o.swell;
  if (o.reference) c.reference = *o.reference;
  if (o.order_drop) c.order_drop = *o.order_drop;
  if (!(c.energy.release_factor >= 1.0 && c.energy.release_factor <= c.energy.factor))
    throw std::invalid_argument("--release must lie between 1 and --ke-factor");
  const auto catalogue = provenance::run_burst_catalogue(store, id, c);
  if (o.csv) std::fputs(csv(catalogue).c_str(), stdout);
  else if (o.json) std::fputs(json(id, catalogue, {}, {}, {}, false).c_str(), stdout);
  else print_table(id, catalogue);
  if (!o.plot) return 0;
  // The figure needs the series; they are read again with the profiles' H.
  const auto data = storage::read_profiles(store.profiles_path(id), [] {
    storage::ReadOptions r;
    r.profiles_from_step = UINT64_MAX;
    return r;
  }());
  std::vector<double> ht, h;
  for (const auto& p : data.profiles) {
    ht.push_back(p.time);
    h.push_back(p.segregation.flow_height);
  }
  provenance::ScratchDir scratch("bursts");
  const auto file = scratch.path() / "bursts.json";
  std::ofstream(file) << json(id, catalogue, data.kinetic_energy, ht, h, true);
  const std::string png = o.output.empty() ? "chute-bursts-" + id.substr(0, 12) + ".png" : o.output;
  return run_python_script("chute bursts", "chute_bursts_plot.py", {file.string(), "-o", png});
}

}  // namespace

void register_bursts(CLI::App& app) {
  auto* cmd = app.add_subcommand("bursts", "The burst catalogue of a run, and its statistics");
  auto o = std::make_shared<BurstsOptions>();
  cmd->add_option("run", o->run, "Run id or a unique prefix of at least 6 hex digits")->required();
  cmd->add_option("--ke-factor", o->ke_factor,
                  "Kinetic energy above this x its running median (default output.burst_factor)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--release", o->release,
                  "A burst's extent: while above this x the median (default 1.5)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--baseline-window", o->baseline, "Running-median window, time units (default 500)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--skip-until", o->skip_until, "Ignore the samples before this flow time")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--swell", o->swell, "The least rise of H in a burst, d (default 0.5)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--reference", o->reference,
                  "Time before the start (after the end) for the order before (after) (default 20)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--order-drop", o->order_drop,
                  "The local order fell: below (1 - this) x before (default 0.3)")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_flag("--csv", o->csv, "Print the catalogue as CSV");
  cmd->add_flag("--json", o->json, "Print the catalogue and its statistics as JSON");
  cmd->add_flag("--plot", o->plot,
                "Draw kinetic energy, H and the layers' order with the bursts shaded");
  cmd->add_option("-o,--output", o->output,
                  "PNG for --plot (default: chute-bursts-<run>.png in the current folder)");
  add_store_option(cmd, o->store);
  cmd->callback([o] { set_exit_code(bursts(*o)); });
}

}  // namespace chute::cli
