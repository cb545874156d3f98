// The recorders of the run pipeline (start source -> engine -> recorders; README,
// "Architecture"). The stepping loop (experiments/stepping.hpp) stops the engine at every step a
// recorder is due; each recorder then gets the canonical state (id order, taken once for
// all of them) and keeps what it is due to keep. `chute run`, `resume`, `fork` and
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
#include <string>
#include <vector>

#include "core/simulation.hpp"
#include "experiments/observables_sample.hpp"
#include "provenance/run/run_schedule.hpp"
#include "storage/snapshot_writer.hpp"

namespace chute::provenance {

inline constexpr std::uint64_t kNeverDue = std::numeric_limits<std::uint64_t>::max();

class Recorder {
 public:
  virtual ~Recorder() = default;
  // The first step after `now` at which this recorder needs the state (kNeverDue: none).
  virtual std::uint64_t next_due(std::uint64_t now) const = 0;
  // Whether it keeps anything at `step` (the state is taken only if some recorder does).
  virtual bool due(std::uint64_t step) const = 0;
  // Called at a step where due(step); `state` is the canonical state there.
  virtual void record(std::uint64_t step, const core::State& state) = 0;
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
// its series' nominal time (run_schedule.hpp).
class ProfileRecorder : public Recorder {
 public:
  ProfileRecorder(SampleSeries profiles, SampleSeries energy,
                  experiments::SegregationNormalizer& normalizer, SampleSink& sink)
      : profiles_(profiles), energy_(energy), normalizer_(normalizer), sink_(sink) {}
  std::uint64_t next_due(std::uint64_t now) const override;
  bool due(std::uint64_t step) const override;
  void record(std::uint64_t step, const core::State& state) override;

 private:
  SampleSeries profiles_, energy_;
  experiments::SegregationNormalizer& normalizer_;
  SampleSink& sink_;
};

// A snapshot file per step of `series`, into `directory` (created when first needed).
class SnapshotRecorder : public Recorder {
 public:
  SnapshotRecorder(SampleSeries series, std::filesystem::path directory,
                   storage::SnapshotOptions options)
      : series_(series), directory_(std::move(directory)), options_(options) {}
  std::uint64_t next_due(std::uint64_t now) const override { return series_.next_after(now); }
  bool due(std::uint64_t step) const override { return series_.on(step); }
  void record(std::uint64_t step, const core::State& state) override;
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
  void record(std::uint64_t step, const core::State& state) override;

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
  // Each recorder due at `step`, in order, with one canonical state of `sim`.
  void record(std::uint64_t step, const core::Simulation& sim) const;
  // The same with a state already taken.
  void record(std::uint64_t step, const core::State& state) const;

 private:
  std::vector<Recorder*> list_;
};

}  // namespace chute::provenance
