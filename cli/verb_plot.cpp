// chute plot RUN [--slice S] [-o DIR]: PNG figures of the run's profiles and time series
// (or of one of its replayed slices), drawn by chute_plot.py (matplotlib + h5py), which is
// installed next to the chute binary. The script draws the numbers Chute computed (flow
// height, window averages, Bagnold fit, steady-state test) and computes none of them.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli/output_path.hpp"
#include "cli/python_script.hpp"
#include "cli/store_option.hpp"
#include "cli/verbs.hpp"
#include "experiments/observables_summary.hpp"
#include "provenance/manifest/manifest_adapters.hpp"
#include "provenance/run/run_bursts.hpp"
#include "provenance/run/run_driver.hpp"
#include "provenance/run/scratch_dir.hpp"
#include "storage/profiles_h5.hpp"
#include "storage/profiles_integrity.hpp"

namespace chute::cli {

namespace {

// The HDF5 file of slice `which` of a run: its 1-based number in the order the slices were
// recorded (as `chute log` lists them), or its name FROM-TO in steps (as `chute replay`
// prints it).
std::filesystem::path slice_file(const storage::RunStore& store, const std::string& id,
                                 const std::string& which) {
  const storage::RunStatus status = store.status(id);
  std::string names;
  for (std::size_t k = 0; k < status.slices.size(); ++k) {
    const auto& s = status.slices[k];
    const std::string name = std::filesystem::path(s.output_file).stem().string();
    const bool number = !which.empty() && std::all_of(which.begin(), which.end(), ::isdigit);
    if ((number && std::stoul(which) == k + 1) || which == name) {
      const auto path = store.run_directory(id) / s.output_file;
      storage::verify_file_sha256(path, s.sha256, "the event log of run " + id);
      return path;
    }
    names += (names.empty() ? "" : ", ") + std::to_string(k + 1) + " (" + name + ")";
  }
  throw std::invalid_argument("run " + id + " has no slice " + which + "; its slices: " +
                              (names.empty() ? "none (make one with chute replay)" : names));
}

// The file to draw: `h5` itself when its summary is complete. A run still in progress has
// no /summary yet, and a file of format_version 1 lacks the steady-state test; then Chute
// computes the summary here from the samples written so far, as the run does at its end
// (over the window ending at the last sample, with the run's own options; no g_cc, which
// needs the final state), into a copy under `scratch` with the same relative name.
std::filesystem::path with_summary(const std::filesystem::path& h5, const std::string& relative,
                                   const provenance::Manifest& m,
                                   const provenance::ScratchDir& scratch) {
  const storage::SummaryState state = storage::summary_state(h5);
  if (state == storage::SummaryState::complete) return h5;
  storage::ProfilesData data = storage::read_profiles(h5);
  if (data.profiles.empty())
    throw std::runtime_error(h5.string() + " holds no profile samples yet");
  experiments::SummaryOptions options = provenance::summary_options(m);
  // A slice is sampled on its own lattice: its file's cadence and window are what count.
  options.average_window = data.meta.average_window;
  options.dt = data.meta.dt;
  const experiments::RunSummary computed =
      experiments::summarize(data.profiles, data.kinetic_energy, options);
  if (state == storage::SummaryState::without_steady)
    data.summary->steady = computed.steady;
  else
    data.summary = computed;
  const std::filesystem::path copy = scratch.path() / relative;
  std::filesystem::create_directories(copy.parent_path());
  storage::write_profiles(copy, data);
  return copy;
}

}  // namespace

void register_plot(CLI::App& app) {
  auto* cmd = app.add_subcommand("plot", "Write PNG figures of a run's profiles");
  auto run = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto slice = std::make_shared<std::string>();
  auto store_flag = std::make_shared<std::optional<std::string>>();
  cmd->add_option("run", *run, "Run id or a unique prefix of at least 6 hex digits")->required();
  cmd->add_option("--slice", *slice,
                  "A replayed slice instead of the run: its number or FROM-TO name");
  cmd->add_option("-o,--output", *out,
                  "Output folder (default: the run's folder/plots, or plots/slice-FROM-TO)");
  add_store_option(cmd, *store_flag);
  cmd->callback([=] {
    refuse_output_inside_store(*out, *store_flag);
    storage::RunStore store = open_store(*store_flag);
    const std::string id = store.resolve_run(*run);
    std::filesystem::path h5 = store.profiles_path(id);
    std::filesystem::path dir = store.run_directory(id) / "plots";
    // Checked before h5py sees it: a damaged HDF5 file can crash the HDF5 library.
    if (slice->empty()) storage::verify_run_profiles(h5, store.status(id));
    if (!slice->empty()) {
      h5 = slice_file(store, id, *slice);
      dir /= "slice-" + h5.stem().string();
    }
    if (!out->empty()) dir = *out;
    // The script tells a slice by its folder, so a copy keeps the relative name.
    const std::string relative =
        slice->empty() ? "profiles.h5" : "slices/" + h5.filename().string();
    const provenance::ScratchDir scratch("plot");
    const provenance::Manifest m = provenance::recorded_manifest(store.status(id));
    const std::filesystem::path drawn = with_summary(h5, relative, m, scratch);
    std::vector<std::string> args = {drawn.string(), "-o", dir.string()};
    // The bursts drawn are the catalogue's (`chute bursts`), with their onset heights.
    for (const auto& e : provenance::run_burst_catalogue(store, id,
                                                         provenance::catalogue_options(store, id))
                             .bursts) {
      char text[128];
      std::snprintf(text, sizeof text, "%.17g:%.17g:%.17g:%.17g", e.burst.start_time,
                    e.burst.peak_time, e.burst.end_time, e.onset_height);
      args.insert(args.end(), {"--burst", text});
    }
    set_exit_code(run_python_script("chute plot", "chute_plot.py", args));
  });
}

}  // namespace chute::cli
