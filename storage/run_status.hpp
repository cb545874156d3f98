// A run's current status as a fold over its event log: nothing about a run is stored
// anywhere else, so this is the one place that interprets the events.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "storage/events.hpp"

namespace chute::storage {

struct CheckpointRef {
  std::uint64_t step = 0;
  std::string address;          // object in the store
  std::string digest;           // state digest at step
  std::string profiles_sha256;  // profiles.h5 as published with it; empty in older logs
  bool operator==(const CheckpointRef&) const = default;
};

struct StepDigest {
  std::uint64_t step = 0;
  std::string digest;
  bool operator==(const StepDigest&) const = default;
};

struct RunStatus {
  std::string run_id;
  std::string manifest;
  std::uint64_t last_step = 0;                     // furthest step any event reports reaching
  std::optional<CheckpointRef> latest_checkpoint;  // highest step; later record wins a tie
  std::vector<CheckpointRef> checkpoints;          // in log order
  // Every distinct (step, digest) from Advanced, Checkpointed and Finished, by step (a step
  // with several digests keeps them in log order). A deterministic run records one digest
  // per step; steps with more are also listed in conflicting_steps (a reproducibility
  // failure worth reporting).
  std::vector<StepDigest> digests;
  std::vector<std::uint64_t> conflicting_steps;
  // Finished, Failed and Stopped describe the latest outcome: progress recorded after them (a
  // resumed or extended run) clears them.
  bool finished = false;
  std::optional<StepDigest> finished_at;
  std::optional<Failed> failure;
  // The latest stop on request (a signal), cleared like failure by later progress.
  std::optional<Stopped> stop;
  std::optional<Forked> fork;  // set if this run was forked from another
  // The step the flow began at, from its FlowStarted record; older logs lack it
  // (storage/flow_start.hpp reads theirs).
  std::optional<std::uint64_t> flow_start_step;
  std::vector<ProfilesWritten> profiles;
  // The SHA-256 profiles.h5 must have now: the one published last (with a checkpoint, or
  // with the finished file), in log order. Empty if the log predates these records.
  std::string profiles_sha256;
  std::vector<Sliced> slices;

  // Nearest checkpoint at or before step (the start of a replay), if any.
  std::optional<CheckpointRef> checkpoint_at_or_before(std::uint64_t step) const;
  // The recorded digest at step, if any (the first one if conflicting).
  std::optional<std::string> digest_at(std::uint64_t step) const;
};

// Throws CorruptDataError if the log does not describe a run: no events, a first event
// other than RunCreated, a second RunCreated, or more than one Forked.
RunStatus fold(const std::vector<Event>& events);

}  // namespace chute::storage
