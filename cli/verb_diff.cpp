// chute diff RUN_A RUN_B [--field phi_c,phi,vx] [--window T1:T2] [-o PNG]: per-field L2 and
// maximum differences of the two runs' time-averaged profiles on z and on z/H
// (provenance/run/diff.hpp), each run's H and segregation index, and a PNG overlaying them
// drawn by chute_diff_plot.py (installed next to the chute binary). --json prints the same
// numbers as one JSON object instead, and no figure (stdout stays one JSON document).
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "cli/json_text.hpp"
#include "cli/mean_text.hpp"
#include "cli/output_path.hpp"
#include "cli/python_script.hpp"
#include "cli/store_option.hpp"
#include "cli/verbs.hpp"
#include "provenance/run/diff.hpp"
#include "provenance/run/scratch_dir.hpp"

namespace chute::cli {

namespace {

struct DiffOptions {
  std::string run_a, run_b;
  std::string fields = "phi_c,phi,vx";
  std::string window;
  std::string output;
  bool no_plot = false;
  bool json = false;
  std::optional<std::string> store;
};

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

int draw(const std::filesystem::path& json, const std::string& png) {
  return run_python_script("chute diff", "chute_diff_plot.py", {json.string(), "-o", png});
}

std::string diff_json(const provenance::DiffReport& r) {
  JsonArray runs;
  for (const auto* run : {&r.a, &r.b})
    runs.add(JsonObject()
                 .text("label", run == &r.a ? "A" : "B")
                 .text("run_id", run->run_id)
                 .count("samples", run->samples)
                 .number("flow_height_d", run->flow_height)
                 .number("index_last", run->segregation_last)
                 .number("index_mean", run->segregation_mean)
                 .number("index_mean_error", run->segregation_error)
                 .number("window_start_tau", run->first_time)
                 .number("window_end_tau", run->last_time)
                 .flag("steady", run->steady.steady)
                 .str());
  JsonArray fields;
  for (const auto& f : r.fields)
    fields.add(JsonObject()
                   .text("field", f.field)
                   .number("l2_z", f.l2_z)
                   .number("max_z", f.max_z)
                   .count("points_z", f.on_z.x.size())
                   .number("l2_z_over_h", f.l2_scaled)
                   .number("max_z_over_h", f.max_scaled)
                   .count("points_z_over_h", f.on_scaled.x.size())
                   .str());
  return JsonObject().raw("runs", runs.str()).raw("fields", fields.str()).str();
}

int diff(const DiffOptions& o) {
  const auto fields = provenance::parse_field_list(o.fields);
  std::optional<provenance::TimeWindow> window;
  if (!o.window.empty()) window = provenance::parse_time_window(o.window);
  refuse_output_inside_store(o.output, o.store);
  storage::RunStore store = open_store(o.store);
  const std::string a = store.resolve_run(o.run_a), b = store.resolve_run(o.run_b);
  const auto r = provenance::diff_runs(store, a, b, fields, window);
  if (o.json) {
    std::printf("%s\n", diff_json(r).c_str());
    return 0;
  }

  std::printf("%-4s %-14s %8s %12s %12s %16s  %-17s %s\n", "", "run", "samples", "H", "S (last)",
              "S (mean +- se)", "window", "steady");
  for (const auto* run : {&r.a, &r.b})
    std::printf("%-4s %-14s %8zu %12s %12s %16s  %-17s %s\n", run == &r.a ? "A" : "B",
                run->run_id.substr(0, 12).c_str(), run->samples, num(run->flow_height).c_str(),
                num(run->segregation_last).c_str(),
                mean_with_error(run->segregation_mean, run->segregation_error).c_str(),
                (num(run->first_time) + ":" + num(run->last_time)).c_str(),
                run->steady.steady ? "yes" : "NOT steady");
  std::printf("\n%-12s %12s %12s %8s %12s %12s %8s\n", "field", "L2 (z)", "max (z)", "points",
              "L2 (z/H)", "max (z/H)", "points");
  for (const auto& f : r.fields)
    std::printf("%-12s %12s %12s %8zu %12s %12s %8zu\n", f.field.c_str(), num(f.l2_z).c_str(),
                num(f.max_z).c_str(), f.on_z.x.size(), num(f.l2_scaled).c_str(),
                num(f.max_scaled).c_str(), f.on_scaled.x.size());
  if (o.no_plot) return 0;
  const std::string png = o.output.empty()
                              ? "chute-diff-" + a.substr(0, 12) + "-" + b.substr(0, 12) + ".png"
                              : o.output;
  provenance::ScratchDir scratch("diff");
  const auto json = scratch.path() / "diff.json";
  provenance::write_diff_json(r, json);
  return draw(json, png);
}

}  // namespace

void register_diff(CLI::App& app) {
  auto* cmd = app.add_subcommand("diff", "Compare two runs' time-averaged profiles");
  auto o = std::make_shared<DiffOptions>();
  cmd->add_option("run_a", o->run_a, "First run (id or unique prefix)")->required();
  cmd->add_option("run_b", o->run_b, "Second run (id or unique prefix)")->required();
  cmd->add_option("--field", o->fields,
                  "Comma-separated fields: phi, phi_fine, phi_coarse, phi_c, vx, vy, vz, "
                  "shear_rate, weight_fine, weight_coarse, var_fine, var_coarse")
      ->capture_default_str();
  cmd->add_option("--window", o->window,
                  "Average the samples with T1 <= t <= T2 (default: each run's final "
                  "averaging window)");
  cmd->add_option("-o,--output", o->output,
                  "PNG to write (default: chute-diff-<A>-<B>.png in the current folder)");
  cmd->add_flag("--no-plot", o->no_plot, "Print the table only");
  cmd->add_flag("--json", o->json, "The table as one JSON object, and no figure");
  add_store_option(cmd, o->store);
  cmd->callback([o] { set_exit_code(diff(*o)); });
}

}  // namespace chute::cli
