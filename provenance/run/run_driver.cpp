#include "provenance/run/run_driver.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <stdexcept>

#include "core/digest.hpp"
#include "core/simulation.hpp"
#include "experiments/observables_summary.hpp"
#include "experiments/rdf.hpp"
#include "provenance/manifest/build_info.hpp"
#include "provenance/manifest/canonical.hpp"
#include "provenance/run/fork.hpp"
#include "provenance/run/lammps_start.hpp"
#include "provenance/manifest/manifest_adapters.hpp"
#include "provenance/run/profiles_identity.hpp"
#include "provenance/run/published_profiles.hpp"
#include "provenance/run/recorders.hpp"
#include "provenance/run/run_check.hpp"
#include "provenance/run/run_schedule.hpp"
#include "experiments/stepping.hpp"
#include "provenance/run/start_sources.hpp"
#include "provenance/run/state_guard.hpp"
#include "provenance/run/stop_request.hpp"
#include "storage/checkpoint.hpp"
#include "storage/profiles_h5.hpp"
#include "storage/profiles_integrity.hpp"
#include "storage/snapshot_writer.hpp"

namespace chute::provenance {

namespace {

storage::ProfilesMeta profiles_meta(const Manifest& m, const storage::ActiveRun& run,
                                    const core::Box& box, std::uint64_t flow_start_step) {
  storage::ProfilesMeta meta;
  meta.flow_start_step = flow_start_step;
  meta.run_id = run.id();
  set_run_identity(meta, run.status().manifest);
  meta.alpha = m.particles.alpha;
  meta.coarse_mass_fraction = m.particles.coarse_mass_fraction;
  meta.angle_deg = m.run.angle_deg;
  meta.phi0 = m.output.bagnold_phi0;
  meta.box_lx = box.lx;
  meta.box_ly = box.ly;
  meta.dt = m.run.dt;
  meta.profile_every = m.output.profile_every;
  meta.kinetic_energy_every = m.output.kinetic_energy_every;
  meta.average_window = m.output.average_window;
  meta.grid = profile_grid(m);
  return meta;
}

// The run's profiles file as the samplers' sink; the file is re-opened in place when its
// samples are recomputed, so the sink reads it through the optional each time.
class RunProfilesSink : public SampleSink {
 public:
  explicit RunProfilesSink(std::optional<PublishedProfiles>& writer) : writer_(writer) {}
  const experiments::ProfileGrid& grid() const override { return writer_->meta().grid; }
  void append_profile(const experiments::TimedProfile& s) override { writer_->append_profile(s); }
  void append_kinetic_energy(const experiments::KineticEnergySample& s) override {
    writer_->append_kinetic_energy(s);
  }

 private:
  std::optional<PublishedProfiles>& writer_;
};

class Execution {
 public:
  Execution(storage::RunStore& store, storage::ActiveRun run, Manifest manifest,
            const DriverOptions& options, std::optional<ForkOrigin> fork = std::nullopt,
            std::string fork_note = {})
      : store_(store),
        run_(std::move(run)),
        m_(std::move(manifest)),
        options_(options),
        fork_(std::move(fork)),
        fork_note_(std::move(fork_note)) {}

  // An error while running is recorded as a Failed event (best effort: a full disk may
  // refuse that too), so `chute ls` and `chute log` say what happened; `chute resume`
  // continues a failed run from its latest checkpoint. Damaged or missing store contents
  // are not: they are reported and the store is left exactly as it was.
  RunResult execute() {
    try {
      return execute_unguarded();
    } catch (const StopRequested&) {
      // Stopped while settling: no checkpoint yet, so a resume starts over (same bits).
      return record_stop(current_step());
    } catch (const storage::CorruptDataError&) {
      throw;
    } catch (const storage::NotFoundError&) {
      throw;
    } catch (const std::exception& e) {
      try {
        run_.append(storage::Failed{e.what(), current_step()});
      } catch (const std::exception&) {
      }
      throw;
    }
  }

 private:
  RunResult execute_unguarded() {
    const storage::RunStatus status = run_.status();
    if (status.finished) {
      // Its profiles are part of the result: a missing or damaged file is said, not printed.
      storage::verify_run_profiles(run_.profiles_path(), status);
      notice("run " + run_.id() + " is already finished at step " +
             std::to_string(status.finished_at->step));
      return {run_.id(), status.finished_at->step, status.finished_at->digest, true};
    }
    if (fork_ && fork_->start_step && status.latest_checkpoint &&
        status.latest_checkpoint->step < *fork_->start_step) {
      // Stopped between recording its parent's checkpoint and its renumbered own: finish that.
      start_renumbered(storage::read_verified_checkpoint(store_.objects(),
                                                         status.latest_checkpoint->address,
                                                         status.latest_checkpoint->digest),
                       *fork_->start_step);
    } else if (status.latest_checkpoint) {
      const IntactCheckpoint latest =
          intact_checkpoint(store_, status, [&](const std::string& t) { notice(t); });
      restore(latest.ref, latest.checkpoint);
    } else if (fork_) {
      start_from_fork();
    } else if (starts_from_lammps_data(m_)) {
      start_from_lammps_data();
    } else {
      build_and_settle();
    }
    flow();
    return result_;
  }

  // The step reached so far (while settling, the pile is not sim_ yet).
  std::uint64_t current_step() const { return sim_ ? sim_->step_count() : settling_step_; }

  void notice(const std::string& text) {
    if (options_.notice) options_.notice(text);
  }

  // Reports a digest to options_.on_digest; remembers a request to stop.
  void report_digest(std::uint64_t step, const std::string& digest) {
    if (options_.on_digest && !options_.on_digest(step, digest)) stop_requested_ = true;
  }

  // The schedule of a flow starting at `flow_start`, and the recorders that follow it.
  void set_schedule(std::uint64_t flow_start) {
    schedule_.emplace(m_, flow_start);
    const RunSchedule& sch = *schedule_;
    samples_.emplace(sch.profiles, sch.kinetic_energy, normalizer_, profiles_sink_, summation(m_));
    snapshots_.emplace(sch.snapshots, run_.directory() / "snapshots", snapshot_options(m_));
    samplers_ = {};
    samplers_.add(*samples_);
    samplers_.add(*snapshots_);
  }

  // A fork's first checkpoint is its parent's checkpoint: the same object (equal state and
  // counters encode to equal bytes), so from here on a fork restores like any run. Every
  // step is idempotent, so a fork killed half-way is completed by `chute resume`.
  void start_from_fork() {
    const ForkOrigin& f = *fork_;
    if (!run_.status().fork) run_.append(forked_event(f, fork_note_));
    const storage::Checkpoint start =
        storage::read_checkpoint(store_.objects(), f.parent_checkpoint);
    if (start.state.step != f.parent_step)
      throw std::runtime_error("fork start " + f.parent_checkpoint + " is a checkpoint at step " +
                               std::to_string(start.state.step) + ", not at step " +
                               std::to_string(f.parent_step));
    const std::string digest = core::to_hex(core::state_digest(start.state));
    verify_fork_start(store_, f, digest);
    record_flow_start(start.flow_start_step);
    const storage::ProfilesMeta meta =
        profiles_meta(m_, run_, start.state.box, start.flow_start_step);
    seed_fork_profiles(store_, f, run_.profiles_path(), meta);
    run_.append(storage::Checkpointed{f.parent_step, digest, f.parent_checkpoint,
                                      storage::file_sha256(run_.profiles_path())});
    notice("fork " + run_.id() + " starts from run " + f.parent_run + " at step " +
           std::to_string(f.parent_step));
    if (f.start_step) {
      report_digest(f.parent_step, digest);
      start_renumbered(start, *f.start_step);
      return;
    }
    restore(*run_.status().latest_checkpoint, start);
    last_digest_ = digest;
    report_digest(f.parent_step, digest);
  }

  // A fork to a smaller dt (fork.hpp): the parent's state, its step renumbered in the
  // child's dt, stored and recorded as the child's own first checkpoint, and run from there.
  void start_renumbered(storage::Checkpoint start, std::uint64_t start_step) {
    const std::uint64_t parent_step = start.state.step;
    apply_fork_start(*fork_, fork_->parent_checkpoint, start.state);  // if perturbed
    start.state.step = start_step;
    const std::string digest = core::to_hex(core::state_digest(start.state));
    const std::string address = storage::write_checkpoint(store_.objects(), start);
    run_.append(storage::Checkpointed{start_step, digest, address,
                                      storage::file_sha256(run_.profiles_path())});
    notice("its step " + std::to_string(parent_step) + " is step " + std::to_string(start_step) +
           " in the new dt " + format_float(m_.run.dt) + " (flow time " +
           format_float(static_cast<double>(start_step - start.flow_start_step) * m_.run.dt) +
           ")");
    restore(*run_.status().latest_checkpoint, start);
    last_digest_ = digest;
    report_digest(start_step, digest);
  }

  // The FlowStarted record, once (a start killed before its first checkpoint repeats it).
  void record_flow_start(std::uint64_t step) {
    const auto recorded = run_.status().flow_start_step;
    if (recorded && *recorded != step)
      throw storage::CorruptDataError("run " + run_.id() + " recorded its flow start at step " +
                                      std::to_string(*recorded) + ", but it starts at step " +
                                      std::to_string(step));
    if (!recorded) run_.append(storage::FlowStarted{step});
  }

  void build_and_settle() {
    StartCallbacks callbacks;
    callbacks.notice = [&](const std::string& t) { notice(t); };
    callbacks.settling = [&](const core::Simulation& sim, std::uint64_t step,
                             std::uint64_t max_steps, double ke) {
      settling_step_ = step;
      guard_state(sim);
      if (options_.progress)
        options_.progress({"settling", step, 0, max_steps, sim.particle_count(), ke});
      if (stop_signal() != 0) throw StopRequested{};
    };
    sim_.emplace(settled_pile(m_, callbacks));
    begin_flow();
  }

  // A data file is taken as a settled (or flowing) start: no settling stage.
  void start_from_lammps_data() {
    const core::State state = lammps_start_state(store_.objects(), m_);
    notice("start: " + std::to_string(state.particles.size()) + " particles from " +
           m_.initial.lammps_data + " (sha256 " + m_.initial.lammps_data_sha256 +
           "), settling skipped");
    sim_.emplace(data_file_start(state, m_));
    begin_flow();
  }

  // The flow starts at the current step: open the profiles and record the first sample and
  // checkpoint (the start every resume, reproduce and fork can rely on).
  void begin_flow() {
    guard_state(*sim_);
    record_flow_start(sim_->step_count());
    set_schedule(sim_->step_count());
    // Samples fall at k * profile_every, the same steps in every reproduction of the
    // manifest; the final state is one of them only when the duration is a multiple.
    // Said once, at the start, rather than adding an off-lattice sample that would make
    // the profile file depend on where a run ended (issue 28, item 13).
    if (schedule_->profiles.active() && schedule_->last_profile_step() != schedule_->end_step)
      notice("note: run.duration " + format_float(m_.run.duration) +
             " is not a multiple of output.profile_every " + format_float(m_.output.profile_every) +
             ": the last profile sample is at flow time " +
             format_float(schedule_->profiles.time_at(schedule_->last_profile_step())) +
             ", not at the end (the summary's window ends there too)");
    const auto path = run_.profiles_path();
    writer_.emplace(path, storage::ProfilesWriter::create(
                              path, profiles_meta(m_, run_, sim_->box(), sim_->step_count())));
    samplers_.record(sim_->step_count(), StepSample(*sim_));
    last_checkpoint_step_ = sim_->step_count();
    checkpoint(sim_->step_count());
  }

  // Continues from stored checkpoint `ref`, already read and verified as `start`.
  void restore(const storage::CheckpointRef& ref, const storage::Checkpoint& start) {
    const auto logged = run_.status().flow_start_step;
    if (logged && *logged != start.flow_start_step)
      throw storage::CorruptDataError("checkpoint " + ref.address + " counts its flow from step " +
                                      std::to_string(start.flow_start_step) + " but run " +
                                      run_.id() + " recorded its flow start at step " +
                                      std::to_string(*logged));
    core::State state = start.state;
    if (fork_) apply_fork_start(*fork_, ref.address, state);  // a perturbed fork's start
    sim_.emplace(std::move(state), simulation_params(m_, /*tilted=*/true));
    set_schedule(start.flow_start_step);
    invocation_start_ = ref.step;
    try {
      writer_.emplace(resume_profiles(run_.profiles_path(), ref, run_.status()));
    } catch (const storage::ProfilesError& e) {
      recompute_profiles(ref, e.what());
      return;
    }
    normalizer_.reference = writer_->segregation_reference();
    last_checkpoint_step_ = ref.step;
    // The state's digest until the next checkpoint: what an invocation reports (and what
    // Finished records) if it stops or finishes without advancing, e.g. resumed at the
    // end step after a kill during finish(), or `resume --until` a time already reached.
    last_digest_ = ref.digest;
    notice("resuming run " + run_.id() + " from its checkpoint at step " +
           std::to_string(ref.step) + " (flow time " +
           std::to_string(schedule_->flow_time(ref.step, m_.run.dt)) + ")");
  }

  // A profiles file that cannot be read (cut short by a full disk, or deleted) is rebuilt:
  // the run restarts from its first checkpoint, which reproduces every sample bit for bit,
  // and the checkpoints it passes up to `ref` are compared with the log instead of being
  // recorded again. The unreadable file is kept beside the new one, never deleted.
  void recompute_profiles(const storage::CheckpointRef& ref, const std::string& why) {
    const auto path = run_.profiles_path();
    const std::string kept = keep_aside(path);
    notice("the profiles of run " + run_.id() + " cannot be read (" + why + ")" +
           (kept.empty() ? "" : "; kept as " + kept) +
           "; recomputing them from the first checkpoint up to step " + std::to_string(ref.step));
    const storage::RunStatus status = run_.status();
    // A fork renumbered to a smaller dt runs from its own first checkpoint (fork.hpp).
    const std::vector<storage::CheckpointRef> own = own_checkpoints(status, fork_);
    const storage::CheckpointRef first =
        *std::min_element(own.begin(), own.end(),
                          [](const auto& a, const auto& b) { return a.step < b.step; });
    storage::Checkpoint start =
        storage::read_verified_checkpoint(store_.objects(), first.address, first.digest);
    const std::uint64_t flow_start = start.flow_start_step;
    const storage::ProfilesMeta meta = profiles_meta(m_, run_, start.state.box, flow_start);
    if (fork_) apply_fork_start(*fork_, first.address, start.state);  // a perturbed fork's start
    sim_.emplace(std::move(start.state), simulation_params(m_, /*tilted=*/true));
    set_schedule(flow_start);
    normalizer_ = {};
    if (fork_) {
      // A fork's samples before its start are its parent's, copied again.
      seed_fork_profiles(store_, *fork_, path, meta);
      writer_.emplace(path, storage::ProfilesWriter::resume(path, first.step));
      normalizer_.reference = writer_->segregation_reference();
    } else {
      writer_.emplace(path, storage::ProfilesWriter::create(path, meta));
      samplers_.record(first.step, StepSample(*sim_));
    }
    last_checkpoint_step_ = first.step;
    last_digest_ = first.digest;
    verify_through_ = ref.step;
    for (const auto& d : status.digests) recorded_.emplace(d.step, d.digest);
  }

  // Moves an unreadable profiles file to profiles.h5.damaged (or -2, -3, ...); returns the
  // new name, or "" if there was no file.
  static std::string keep_aside(const std::filesystem::path& path) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) return {};
    for (int n = 1;; ++n) {
      std::filesystem::path aside = path;
      aside += n == 1 ? ".damaged" : ".damaged-" + std::to_string(n);
      if (std::filesystem::exists(aside, ec)) continue;
      std::filesystem::rename(path, aside);
      return aside.string();
    }
  }

  void flow() {
    const RunSchedule& sch = *schedule_;
    std::uint64_t stop = sch.end_step;
    if (options_.until_flow_time)
      stop = std::min(stop, sch.flow_start_step + static_cast<std::uint64_t>(std::llround(
                                                      *options_.until_flow_time / m_.run.dt)));
    if (options_.max_flow_steps)
      stop = std::min(stop,
                      std::max(sim_->step_count(), invocation_start_) + *options_.max_flow_steps);
    const std::uint64_t begin = sim_->step_count();
    // Digests a reproduction asks for between checkpoints (a checkpoint reports its own).
    DigestRecorder digests(
        options_.digest_steps,
        [&](std::uint64_t step, const std::string& digest) { report_digest(step, digest); },
        [&](std::uint64_t step) { return sch.is_checkpoint_step(step); });
    experiments::SteppingPlan plan;
    plan.end = stop;
    // The next step anything happens at: a sample or snapshot (the recorders, as in a
    // replay), a digest asked for, a checkpoint, or the end.
    plan.next_due = [&](std::uint64_t now) {
      return std::min({samplers_.next_due(now), digests.next_due(now),
                       sch.checkpoints.next_after(now), sch.end_step, stop});
    };
    plan.stop = [&] { return stop_requested_ || stop_signal() != 0; };
    plan.at_step = [&](std::uint64_t, std::uint64_t target) {
      guard_state(*sim_);
      progress("flowing", target, begin, stop, -1.0);
      const bool checkpoint_due = sch.is_checkpoint_step(target);
      if (!samplers_.due(target) && !checkpoint_due && !digests.due(target)) return;
      // One sample of this step for every recorder (the canonical state taken once, and
      // only if one needs it: exact sums do not); samples before the checkpoint that
      // publishes them.
      const StepSample at(*sim_);
      samplers_.record(target, at);
      if (checkpoint_due) checkpoint(target, at.state());
      if (digests.due(target)) digests.record(target, at);
    };
    experiments::step_through(*sim_, plan);
    const std::uint64_t step = sim_->step_count();
    if (step == sch.end_step) {
      finish();
    } else {
      // An early stop leaves a resumable run: make sure its end is a checkpoint.
      if (last_checkpoint_step_ != step) checkpoint(step);
      writer_->close();
      result_ = {run_.id(), step, last_digest_, false};
      if (step < stop && stop_signal() != 0) result_ = record_stop(step);
    }
  }

  // A stop on request (stop_request.hpp), after the checkpoint at `step` if there is one.
  RunResult record_stop(std::uint64_t step) {
    const int sig = stop_signal();
    run_.append(storage::Stopped{signal_name(sig), step});
    notice("run " + run_.id() + " stopped by " + signal_name(sig) + " at step " +
           std::to_string(step) + "; `chute resume " + run_.id().substr(0, 12) + "` continues it");
    RunResult r{run_.id(), step, last_digest_, false};
    r.stop_signal = sig;
    return r;
  }

  void checkpoint(std::uint64_t step) { checkpoint(step, sim_->state()); }

  // At a checkpoint step: records the checkpoint of state `st`, or, for a step already on
  // record while the profiles are recomputed (recompute_profiles), verifies it instead.
  void checkpoint(std::uint64_t step, const core::State& st) {
    const std::string digest = core::to_hex(core::state_digest(st));
    const bool on_record = verify_through_ && step <= *verify_through_;
    if (on_record)
      verify_recorded(step, digest);
    else
      record_checkpoint(step, st, digest);
    writer_->commit();
    last_checkpoint_step_ = step;
    last_digest_ = digest;
    if (!on_record) report_digest(step, digest);
  }

  // Recomputing profiles: this state is on record already; its digest must be the log's.
  // The profiles sampled up to here are published as a checkpoint would publish them.
  void verify_recorded(std::uint64_t step, const std::string& digest) {
    const auto it = recorded_.find(step);
    if (it != recorded_.end() && it->second != digest)
      throw std::runtime_error("recomputing the profiles of run " + run_.id() + ": step " +
                               std::to_string(step) + " has digest " + digest +
                               " but the log recorded " + it->second);
    writer_->publish();
  }

  // The checkpoint object, then the log's Advanced and Checkpointed records naming it and
  // the profiles published with it.
  void record_checkpoint(std::uint64_t step, const core::State& st, const std::string& digest) {
    const std::string profiles_sha256 = writer_->publish();
    const std::string address =
        storage::write_checkpoint(store_.objects(), {st, schedule_->flow_start_step});
    storage::Advanced advanced{last_checkpoint_step_, step, digest,
                               static_cast<std::uint32_t>(sim_->ranks()),
                               static_cast<std::uint32_t>(omp_get_max_threads())};
    advanced.build = build_label();
    if (sim_->ranks() > 1) {
      // the communicator counts for the process's life: the segment's share is the change
      const core::Simulation::RankTotals now = sim_->rank_totals();
      advanced.messages = now.messages - comm_recorded_.messages;
      advanced.exchange_bytes = now.exchange_bytes - comm_recorded_.exchange_bytes;
      advanced.comm_nanoseconds = now.comm_nanoseconds - comm_recorded_.comm_nanoseconds;
      comm_recorded_ = now;
    }
    run_.append(advanced);
    run_.append(storage::Checkpointed{step, digest, address, profiles_sha256});
  }

  void finish() {
    const std::uint64_t step = sim_->step_count();
    // The summary goes into the staged copy, which replaces profiles.h5 only once
    // ProfilesWritten records its hash (provenance/run/published_profiles.hpp).
    const auto path = writer_->stage();
    try {
      write_summary(path);
    } catch (...) {
      writer_->discard_staged();  // no record names it: a full disk leaves nothing behind
      throw;
    }
    run_.append(storage::ProfilesWritten{schedule_->flow_start_step, step, 0.0,
                                         schedule_->flow_time(step, m_.run.dt), "profiles.h5",
                                         storage::file_sha256(path)});
    writer_->commit();
    run_.append(storage::Finished{step, last_digest_});
    result_ = {run_.id(), step, last_digest_, true};
  }

  // The run's summary, into the staged profile file at `path`.
  void write_summary(const std::filesystem::path& path) {
    // The summary averages the final window of profiles; read only those arrays back.
    storage::ReadOptions ro;
    const experiments::SummaryOptions so = summary_options(m_);
    ro.profiles_from_step = experiments::summary_first_step(schedule_->last_profile_step(), so);
    storage::ProfilesData data = storage::read_profiles(path, ro);
    experiments::RdfOptions rdf_options;
    rdf_options.alpha = m_.particles.alpha;
    const core::State st = sim_->state();
    std::optional<experiments::Rdf> rdf;
    if (m_.particles.coarse_mass_fraction > 0.0)
      rdf = experiments::radial_distribution(st.particles, st.box, rdf_options);
    const auto summary = experiments::summarize(data.profiles, data.kinetic_energy, so, rdf);
    auto writer = storage::ProfilesWriter::open(path);
    writer.write_summary(summary);
    writer.finalize();
  }

  void progress(const char* phase, std::uint64_t step, std::uint64_t from, std::uint64_t to,
                double ke) {
    if (!options_.progress) return;
    options_.progress(
        {phase, step, from, to, sim_->particle_count(), ke >= 0 ? ke : sim_->kinetic_energy_exact()});
  }

  storage::RunStore& store_;
  storage::ActiveRun run_;
  Manifest m_;
  DriverOptions options_;
  std::optional<ForkOrigin> fork_;
  std::string fork_note_;
  bool stop_requested_ = false;
  std::optional<core::Simulation> sim_;
  std::optional<RunSchedule> schedule_;
  std::optional<PublishedProfiles> writer_;
  experiments::SegregationNormalizer normalizer_;
  RunProfilesSink profiles_sink_{writer_};
  // The samplers of the profiles file and the snapshots, set with the schedule.
  std::optional<ProfileRecorder> samples_;
  std::optional<SnapshotRecorder> snapshots_;
  Recorders samplers_;
  std::uint64_t last_checkpoint_step_ = 0;
  std::string last_digest_;
  // Over ranks: the communicator's totals when the last Advanced record was written.
  core::Simulation::RankTotals comm_recorded_;
  std::uint64_t invocation_start_ = 0;  // the step this invocation resumed from
  std::uint64_t settling_step_ = 0;     // the last settling check's step
  // While recomputing profiles: checkpoints up to this step are verified, not recorded.
  std::optional<std::uint64_t> verify_through_;
  std::map<std::uint64_t, std::string> recorded_;
  RunResult result_;
};

}  // namespace

RunResult start_run(storage::RunStore& store, const Manifest& manifest,
                    const DriverOptions& options, const std::string* lammps_data) {
  if (starts_from_lammps_data(manifest)) {
    if (manifest.initial.lammps_data_sha256.empty())
      throw std::invalid_argument("initial.lammps_data is set but its SHA-256 is not pinned");
    if (!lammps_data && !store.objects().contains(manifest.initial.lammps_data_sha256))
      throw std::runtime_error("the start data " + manifest.initial.lammps_data_sha256 +
                               " is not in the store");
  }
  const std::string canonical = canonical_text(manifest, build_info());
  const std::string id = run_id(canonical);
  if (store.has_created_run(id))
    throw std::runtime_error("run " + id + " already exists in " + store.root().string() +
                             "; continue it with `chute resume " + id.substr(0, 12) + "`");
  // The data file becomes an object before the run exists: a run never names an absent start.
  if (lammps_data) {
    const std::string address = store.objects().put(*lammps_data);
    if (address != manifest.initial.lammps_data_sha256)
      throw std::invalid_argument("the start data given does not have the pinned SHA-256");
  }
  storage::ActiveRun run = store.create_run(id, canonical);
  Execution exec(store, std::move(run), manifest, options);
  return exec.execute();
}

RunResult resume_run(storage::RunStore& store, const std::string& run_id,
                     const DriverOptions& options) {
  storage::ActiveRun run = store.open_run(run_id);
  if (!run.recovery_warning().empty() && options.notice) options.notice(run.recovery_warning());
  const storage::RunStatus status = run.status();
  require_genuine(status, run_id);
  const CanonicalRecord record = recorded_record(status);
  if (record.code.commit != build_info().commit || record.code.dirty != build_info().dirty ||
      record.code.flags != build_info().flags || record.code.compiler != build_info().compiler) {
    if (options.notice)
      options.notice("note: this binary's code version differs from the run's (recorded commit " +
                     record.code.commit + (record.code.dirty ? "-dirty" : "") + ", this build " +
                     build_info().commit + (build_info().dirty ? "-dirty" : "") + "); continuing");
  }
  Execution exec(store, std::move(run), record.manifest, options, record.fork);
  return exec.execute();
}

RunResult start_recorded_run(storage::RunStore& store, const std::string& canonical,
                             const DriverOptions& options, const std::string& fork_note) {
  CanonicalRecord record = parse_canonical(canonical, "recorded manifest");
  const std::string id = run_id(canonical);
  if (store.has_run(id))
    throw std::runtime_error("run " + id + " already exists in " + store.root().string());
  storage::ActiveRun run = store.create_run(id, canonical);
  Execution exec(store, std::move(run), std::move(record.manifest), options, std::move(record.fork),
                 fork_note);
  return exec.execute();
}

}  // namespace chute::provenance
