// The recorders of the run pipeline (start source -> engine -> recorders; README,
// "Architecture"). The stepping loop (experiments/stepping.hpp) stops the engine at every step a
// recorder is due; each recorder then gets the step's sample (StepSample: the canonical
// state, taken once for all of them and only if one needs it, or exact sums over the
// ranks) and keeps what it is due to keep. `chute run`, `resume`, `fork` and
// `reproduce` (run_driver.cpp) and `chute replay` (replay.cpp) differ in which recorders
// they pick, not in how a sample is made.
//
// The event log and its checkpoints are the run driver's own (crash safety orders them
// with the profile file's publication); the others are here.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/simulation.hpp"
#include "experiments/observables_sample.hpp"
#include "experiments/sampling_sums.hpp"
#include "provenance/run/run_schedule.hpp"
#include "storage/snapshot_writer.hpp"

namespace chute::provenance {

inline constexpr std::uint64_t kNeverDue = std::numeric_limits<std::uint64_t>::max();

// What the recorders due at one step sample: the engine, whose canonical state (id order)
// is taken at most once and only when a recorder asks for it (over ranks a gather onto the
// leader), or a state taken already. Exact sums (output.summation = "exact") come from the
// engine's ranks without the state, or from the state: the same bits either way.
class StepSample {
 public:
  explicit StepSample(const core::Simulation& sim) : sim_(&sim) {}
  StepSample(const core::State& state) : state_(&state) {}  // NOLINT: a state is a sample
  const core::State& state() const;
  experiments::SumsSource sums() const;
  const core::Box& box() const { return sim_ ? sim_->box() : state_->box; }
  // Whether the state was taken (tests: a sample from sums alone gathers nothing).
  bool state_taken() const { return state_ != nullptr || taken_.has_value(); }

 private:
  const core::Simulation* sim_ = nullptr;
  const core::State* state_ = nullptr;
  mutable std::optional<core::State> taken_;
};

class Recorder {
 public:
  virtual ~Recorder() = default;
  // The first step after `now` at which this recorder needs the state (kNeverDue: none).
  virtual std::uint64_t next_due(std::uint64_t now) const = 0;
  // Whether it keeps anything at `step` (nothing is sampled unless some recorder does).
  virtual bool due(std::uint64_t step) const = 0;
  // Called at a step where due(step), with that step's sample.
  virtual void record(std::uint64_t step, const StepSample& at) = 0;
};

// Where profile and kinetic-energy samples go: the run's profiles file, held until the
// next checkpoint publishes it (published_profiles.hpp), or a replay's slice.
class SampleSink {
 public:
  virtual ~SampleSink() = default;
  virtual const experiments::ProfileGrid& grid() const = 0;
  virtual void append_profile(const experiments::TimedProfile& sample) = 0;
  virtual void append_kinetic_energy(const experiments::KineticEnergySample& sample) = 0;
};

// A profile on `profiles`' steps and a kinetic-energy row on `energy`'s, each labelled with
// its series' nominal time (run_schedule.hpp), summed as `summation` says (from the state
// in id order, or exactly over the ranks: experiments/sampling_sums.hpp).
class ProfileRecorder : public Recorder {
 public:
  ProfileRecorder(SampleSeries profiles, SampleSeries energy,
                  experiments::SegregationNormalizer& normalizer, SampleSink& sink,
                  experiments::Summation summation)
      : profiles_(profiles), energy_(energy), normalizer_(normalizer), sink_(sink),
        summation_(summation) {}
  std::uint64_t next_due(std::uint64_t now) const override;
  bool due(std::uint64_t step) const override;
  void record(std::uint64_t step, const StepSample& at) override;

 private:
  SampleSeries profiles_, energy_;
  experiments::SegregationNormalizer& normalizer_;
  SampleSink& sink_;
  experiments::Summation summation_;
};

// A snapshot file per step of `series`, into `directory` (created when first needed).
class SnapshotRecorder : public Recorder {
 public:
  SnapshotRecorder(SampleSeries series, std::filesystem::path directory,
                   storage::SnapshotOptions options)
      : series_(series), directory_(std::move(directory)), options_(options) {}
  std::uint64_t next_due(std::uint64_t now) const override { return series_.next_after(now); }
  bool due(std::uint64_t step) const override { return series_.on(step); }
  void record(std::uint64_t step, const StepSample& at) override;
  std::size_t written() const { return written_; }

 private:
  SampleSeries series_;
  std::filesystem::path directory_;
  storage::SnapshotOptions options_;
  std::size_t written_ = 0;
};

// The state digest at each of `steps`, handed to `report`. Steps in `skip` are left out
// (a run's checkpoints report their own digest).
class DigestRecorder : public Recorder {
 public:
  using Report = std::function<void(std::uint64_t step, const std::string& digest)>;
  DigestRecorder(std::vector<std::uint64_t> steps, Report report,
                 std::function<bool(std::uint64_t)> skip = {});
  std::uint64_t next_due(std::uint64_t now) const override;
  bool due(std::uint64_t step) const override;
  void record(std::uint64_t step, const StepSample& at) override;

 private:
  std::vector<std::uint64_t> steps_;  // sorted, unique
  Report report_;
  std::function<bool(std::uint64_t)> skip_;
};

// A set of recorders, asked in the order they were added.
class Recorders {
 public:
  void add(Recorder& r) { list_.push_back(&r); }
  std::uint64_t next_due(std::uint64_t now) const;
  bool due(std::uint64_t step) const;
  // Each recorder due at `step`, in order, with the one sample of that step.
  void record(std::uint64_t step, const StepSample& at) const;

 private:
  std::vector<Recorder*> list_;
};

}  // namespace chute::provenance
