#include "provenance/run/replay.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <stdexcept>

#include "core/simulation.hpp"
#include "experiments/bursts.hpp"
#include "provenance/manifest/canonical.hpp"
#include "provenance/run/fork.hpp"
#include "provenance/run/run_bursts.hpp"
#include "provenance/manifest/manifest_adapters.hpp"
#include "provenance/run/recorders.hpp"
#include "provenance/run/run_schedule.hpp"
#include "experiments/stepping.hpp"
#include "storage/atomic_file.hpp"
#include "storage/checkpoint.hpp"
#include "storage/flow_start.hpp"
#include "storage/posix_io.hpp"
#include "storage/profiles_h5.hpp"
#include "storage/profiles_integrity.hpp"
#include "storage/snapshot_writer.hpp"

namespace chute::provenance {
namespace fs = std::filesystem;

namespace {

storage::ReadOptions series_only() {
  storage::ReadOptions o;
  o.profiles_from_step = std::numeric_limits<std::uint64_t>::max();
  return o;
}

std::string time_text(double t) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", t);
  return buf;
}

// The default sampling interval: a tenth of the run's kinetic-energy interval, so every
// sample of the run (at the nominal times k * every, run_schedule.hpp) is also one of the
// slice, at the same step and with the same time label.
double default_every(double run_every, double dt) {
  return run_every > 0.0 ? run_every / 10.0 : dt;
}

// Removes the temporaries of an unfinished replay unless it was published.
struct TempPaths {
  std::vector<fs::path> paths;
  bool published = false;
  ~TempPaths() {
    if (published) return;
    std::error_code ec;
    for (const auto& p : paths) fs::remove_all(p, ec);
  }
};

// Where a replay starts and what it samples: the window in steps (flow times counted from
// the run's flow start), the nearest stored checkpoint at or before it, and the sampling
// lattice. Throws for a window the run cannot replay; nothing is written yet.
struct ReplayPlan {
  ReplayResult result;  // steps, start checkpoint step, interval, file
  storage::CheckpointRef start;
  SampleSeries lattice;
  std::uint64_t flow_start = 0;
};

ReplayPlan plan_replay(const storage::RunStore& store, const storage::RunStatus& status,
                       const Manifest& m, const ReplayRequest& request) {
  const double dt = m.run.dt;
  // Only checkpoints whose objects are here can start a replay (an imported run carries
  // the ones it was exported with).
  // A fork to a smaller dt replays from its own checkpoints only (fork.hpp).
  const auto fork = recorded_record(status).fork;
  std::vector<storage::CheckpointRef> stored;
  for (const auto& c : own_checkpoints(status, fork))
    if (store.objects().contains(c.address)) stored.push_back(c);
  if (stored.empty())
    throw std::runtime_error("run " + status.run_id + " has no stored checkpoint to replay from");
  std::sort(stored.begin(), stored.end(),
            [](const auto& a, const auto& b) { return a.step < b.step; });
  const std::optional<std::uint64_t> recorded_start = storage::recorded_flow_start(store, status);
  if (!recorded_start)
    throw std::runtime_error("run " + status.run_id + " does not say where its flow started " +
                             "(a fork whose parent is not in this store)");
  const std::uint64_t flow_start = *recorded_start;

  if (!(request.from_time >= 0.0) || !(request.to_time > request.from_time))
    throw std::invalid_argument("replay window " + time_text(request.from_time) + " to " +
                                time_text(request.to_time) + ": expected 0 <= --from < --to");
  ReplayResult r;
  r.from_step = flow_start + static_cast<std::uint64_t>(std::llround(request.from_time / dt));
  r.to_step = flow_start + static_cast<std::uint64_t>(std::llround(request.to_time / dt));
  if (r.to_step > status.last_step)
    throw std::invalid_argument("replay window ends at flow time " + time_text(request.to_time) +
                                " but run " + status.run_id +
                                " has recorded steps only up to flow time " +
                                time_text(static_cast<double>(status.last_step - flow_start) * dt));
  if (r.to_step <= r.from_step)
    throw std::invalid_argument("replay window " + time_text(request.from_time) + " to " +
                                time_text(request.to_time) + " is shorter than one step");
  std::optional<storage::CheckpointRef> start;
  for (const auto& c : stored)
    if (c.step <= r.from_step) start = c;
  if (!start)
    throw std::invalid_argument(
        "run " + status.run_id + " has no stored checkpoint at or before flow time " +
        time_text(request.from_time) + " (its first stored one is at flow time " +
        time_text(static_cast<double>(stored.front().step - flow_start) * dt) +
        (status.fork ? "; a fork starts at its parent's checkpoint: replay the parent" : "") + ")");
  r.start_checkpoint_step = start->step;
  if (request.every && !(*request.every > 0.0)) throw std::invalid_argument("--every must be > 0");
  const double every =
      request.every ? *request.every : default_every(m.output.kinetic_energy_every, dt);
  // The slice's samples: the run's nominal-time series at `every`, inside the window.
  const SampleSeries lattice(every, dt, flow_start, r.to_step);
  r.every_steps = steps_of(lattice.every, dt);
  r.file = "slices/" + std::to_string(r.from_step) + "-" + std::to_string(r.to_step) + ".h5";
  return {r, *start, lattice, flow_start};
}

// Where a slice's files go: written under temporary names in the run's slices/ folder, and
// renamed into place once complete.
struct SlicePaths {
  fs::path slices;
  fs::path final_file;  // slices/<from_step>-<to_step>.h5
  fs::path temp_file;
  fs::path final_snapshots;  // slices/<from_step>-<to_step>-snapshots
  fs::path temp_snapshots;
};

SlicePaths slice_paths(const fs::path& run_directory, const std::string& file) {
  const std::string name = fs::path(file).stem().string();  // "<from_step>-<to_step>"
  const std::string temp(storage::TempFile::kPrefix);
  SlicePaths p;
  p.slices = run_directory / "slices";
  p.final_file = run_directory / file;
  p.temp_file = p.slices / (temp + name + ".h5");
  p.final_snapshots = p.slices / (name + "-snapshots");
  p.temp_snapshots = p.slices / (temp + name + "-snapshots");
  return p;
}

// The run's log records this window's slice and its file is there: nothing to do.
bool already_sliced(const storage::RunStatus& status, const ReplayResult& r,
                    const fs::path& final_file) {
  for (const auto& s : status.slices)
    if (s.from_step == r.from_step && s.to_step == r.to_step && fs::is_regular_file(final_file))
      return true;
  return false;
}

// The run's own grid and normalization, so shared samples agree bit for bit: the meta of
// its verified profile file at the slice's interval, and its first segregation index.
struct SliceFrame {
  experiments::SegregationNormalizer normalizer;
  storage::ProfilesMeta meta;
};

SliceFrame run_frame(const storage::ActiveRun& run, const storage::RunStatus& status,
                     double every) {
  const fs::path run_profiles = run.profiles_path();
  if (!fs::is_regular_file(run_profiles))
    throw std::runtime_error("run " + run.id() + " has no profile file " + run_profiles.string());
  storage::verify_run_profiles(run_profiles, status);
  const storage::ProfilesData recorded = storage::read_profiles(run_profiles, series_only());
  SliceFrame frame;
  if (!recorded.profiles.empty())
    frame.normalizer.reference = recorded.profiles.front().segregation.index;
  frame.meta = recorded.meta;
  frame.meta.profile_every = every;
  frame.meta.kinetic_energy_every = frame.meta.profile_every;
  return frame;
}

// We hold the run's lock, so any temporary here is an interrupted replay's.
void remove_interrupted_replays(const fs::path& slices) {
  storage::make_directories_durably(slices);
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(slices))
    if (storage::is_temp_name(e.path().filename().string())) fs::remove_all(e.path(), ec);
}

// The slice file as the samplers' sink, counting what it is given.
class SliceSink : public SampleSink {
 public:
  SliceSink(storage::ProfilesWriter& writer, const storage::ProfilesMeta& meta)
      : writer_(writer), meta_(meta) {}
  const experiments::ProfileGrid& grid() const override { return meta_.grid; }
  void append_profile(const experiments::TimedProfile& s) override {
    writer_.append_profile(s);
    ++profiles;
  }
  void append_kinetic_energy(const experiments::KineticEnergySample& s) override {
    writer_.append_kinetic_energy(s);
    ++energies;
  }
  std::size_t profiles = 0, energies = 0;

 private:
  storage::ProfilesWriter& writer_;
  const storage::ProfilesMeta& meta_;
};

// Another recorder, from step `first` on: a replay samples its window, not the steps
// between its start checkpoint and the window.
class FromStep : public Recorder {
 public:
  FromStep(Recorder& inner, std::uint64_t first) : inner_(inner), first_(first) {}
  std::uint64_t next_due(std::uint64_t now) const override {
    return inner_.next_due(std::max(now + 1, first_) - 1);
  }
  bool due(std::uint64_t step) const override { return step >= first_ && inner_.due(step); }
  void record(std::uint64_t step, const StepSample& at) override { inner_.record(step, at); }

 private:
  Recorder& inner_;
  std::uint64_t first_;
};

// Steps from the start checkpoint to the window's end, stopping at every lattice step in
// the window to sample (`samplers`) and at every step whose digest the run recorded to
// compare it: a replay that diverges throws before anything is recorded.
void resimulate(core::Simulation& sim, const std::string& run_id, const storage::RunStatus& status,
                const ReplayPlan& window, const Recorders& samplers,
                const ReplayCallbacks& callbacks, ReplayResult& r) {
  const storage::CheckpointRef& start = window.start;
  std::vector<std::uint64_t> recorded_steps;
  for (const auto& d : status.digests) recorded_steps.push_back(d.step);
  DigestRecorder verifier(recorded_steps, [&](std::uint64_t step, const std::string& digest) {
    const std::string recorded = *status.digest_at(step);
    if (digest != recorded)
      throw std::runtime_error("replay of run " + run_id + " diverged at step " +
                               std::to_string(step) + ": recorded digest " + recorded +
                               ", replayed " + digest + "; nothing was recorded");
    ++r.verified_digests;
  });
  samplers.record(start.step, StepSample(sim));  // its digest was verified on reading
  experiments::SteppingPlan plan;
  plan.end = r.to_step;
  plan.next_due = [&](std::uint64_t now) {
    return std::min({samplers.next_due(now), verifier.next_due(now), r.to_step});
  };
  plan.at_step = [&](std::uint64_t, std::uint64_t now) {
    if (callbacks.progress)
      callbacks.progress(
          {"replaying", now, start.step, r.to_step, sim.particle_count(), sim.kinetic_energy_exact()});
    if (!verifier.due(now) && !samplers.due(now)) return;
    const StepSample at(sim);
    if (verifier.due(now))
      verifier.record(now, at);  // first: nothing is sampled from a diverged state
    samplers.record(now, at);
  };
  experiments::step_through(sim, plan);
}

// Renames the finished slice file, and its snapshots if any, from their temporary names.
void publish_slice(const SlicePaths& paths, bool snapshots) {
  fs::rename(paths.temp_file, paths.final_file);
  if (snapshots) {
    std::error_code ec;
    fs::remove_all(paths.final_snapshots, ec);  // left by a replay killed between its renames
    fs::rename(paths.temp_snapshots, paths.final_snapshots);
  }
  storage::fsync_directory(paths.slices);
}

}  // namespace

ReplayResult replay_window(storage::RunStore& store, const ReplayRequest& request,
                           const ReplayCallbacks& callbacks) {
  auto notice = [&](const std::string& s) {
    if (callbacks.notice) callbacks.notice(s);
  };
  storage::ActiveRun run = store.open_run(request.run_id);
  if (!run.recovery_warning().empty()) notice(run.recovery_warning());
  const storage::RunStatus status = run.status();
  const Manifest m = recorded_manifest(status);

  const ReplayPlan window = plan_replay(store, status, m, request);
  ReplayResult r = window.result;
  const storage::CheckpointRef& start = window.start;
  const SlicePaths paths = slice_paths(run.directory(), r.file);
  if (already_sliced(status, r, paths.final_file)) {
    r.already_recorded = true;
    return r;
  }
  SliceFrame frame = run_frame(run, status, window.lattice.every);

  remove_interrupted_replays(paths.slices);
  TempPaths temps;
  temps.paths = {paths.temp_file, paths.temp_snapshots};
  auto writer = storage::ProfilesWriter::create(paths.temp_file, frame.meta);
  if (request.snapshots) fs::create_directories(paths.temp_snapshots);
  // The slice's samplers: profiles and kinetic energy on the window's lattice, labelled
  // with its nominal times and normalized by the run's own reference; snapshots if asked.
  SliceSink sink(writer, frame.meta);
  ProfileRecorder samples(window.lattice, window.lattice, frame.normalizer, sink, summation(m));
  SnapshotRecorder snapshots(window.lattice, paths.temp_snapshots, snapshot_options(m));
  FromStep window_samples(samples, r.from_step), window_snapshots(snapshots, r.from_step);
  Recorders samplers;
  samplers.add(window_samples);
  if (request.snapshots) samplers.add(window_snapshots);

  core::State state =
      storage::read_verified_checkpoint(store.objects(), start.address, start.digest).state;
  // A perturbed fork's start is its parent's state, perturbed as it begins (fork.hpp).
  if (const auto fork = recorded_record(status).fork)
    apply_fork_start(*fork, start.address, state);
  core::Simulation sim(std::move(state), simulation_params(m, /*tilted=*/true));
  notice("replaying run " + run.id().substr(0, 12) + " from its checkpoint at flow time " +
         time_text(static_cast<double>(start.step - window.flow_start) * m.run.dt) +
         ", sampling every " + std::to_string(r.every_steps) + " steps from flow time " +
         time_text(request.from_time) + " to " + time_text(request.to_time));
  resimulate(sim, run.id(), status, window, samplers, callbacks, r);
  r.profile_samples = sink.profiles;
  r.energy_samples = sink.energies;
  r.snapshots = snapshots.written();

  writer.finalize();
  publish_slice(paths, request.snapshots);
  temps.published = true;
  run.append(
      storage::Sliced{r.from_step, r.to_step, r.file, storage::file_sha256(paths.final_file)});
  return r;
}

std::vector<experiments::Burst> run_bursts(const storage::RunStore& store,
                                           const std::string& run_id) {
  // The catalogue's bursts with the run's own thresholds: `chute bursts` numbers the same.
  std::vector<experiments::Burst> out;
  for (const auto& b : run_burst_catalogue(store, run_id, catalogue_options(store, run_id)).bursts)
    out.push_back(b.burst);
  return out;
}

std::pair<double, double> burst_window(const experiments::Burst& burst,
                                       std::optional<double> margin) {
  const double m = margin ? *margin : std::max(0.5 * (burst.end_time - burst.start_time), 1.0);
  return {std::max(0.0, burst.start_time - m), burst.end_time + m};
}

}  // namespace chute::provenance
