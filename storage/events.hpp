// The records of a run's event log, as C++ values, and their Cap'n Proto encoding
// (storage/events.capnp). A run is the fold of its events (run_status.hpp); framing on disk
// is event_log.hpp's job.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <variant>

namespace chute::storage {

// First record of every run.
struct RunCreated {
  std::string run_id;
  std::string manifest;  // canonical manifest text
  bool operator==(const RunCreated&) const = default;
};

// Simulated from from_step to to_step; digest (SHA-256 hex) is the state at to_step.
struct Advanced {
  std::uint64_t from_step = 0;
  std::uint64_t to_step = 0;
  std::string digest;
  std::uint32_t ranks = 0;    // 0: not recorded (logs written before ranks were)
  std::uint32_t threads = 0;
  // Over several ranks, summed over them (events.capnp): the exchanges' messages and bytes
  // and the time in communication since the process's previous record; 0 otherwise.
  std::uint64_t messages = 0;
  std::uint64_t exchange_bytes = 0;
  std::uint64_t comm_nanoseconds = 0;
  // The build that computed the segment (events.capnp); empty in older logs.
  std::string build;
  bool operator==(const Advanced&) const = default;
};

// The state at step, with that digest, is stored as object address.
struct Checkpointed {
  std::uint64_t step = 0;
  std::string digest;
  std::string address;
  // SHA-256 of profiles.h5 as published with this checkpoint; empty in older logs.
  std::string profiles_sha256;
  bool operator==(const Checkpointed&) const = default;
};

// Profile samples for [from_step, to_step] were written to file (relative to the run dir).
struct ProfilesWritten {
  std::uint64_t from_step = 0;
  std::uint64_t to_step = 0;
  double from_time = 0.0;
  double to_time = 0.0;
  std::string file;
  std::string sha256;  // of the finished file; empty in older logs
  bool operator==(const ProfilesWritten&) const = default;
};

// Reached the planned end.
struct Finished {
  std::uint64_t step = 0;
  std::string digest;
  bool operator==(const Finished&) const = default;
};

// Stopped with an error at step.
struct Failed {
  std::string reason;
  std::uint64_t step = 0;
  bool operator==(const Failed&) const = default;
};

// This run continues another run's checkpoint with changed parameters.
struct Forked {
  std::string parent_run_id;
  std::uint64_t parent_step = 0;
  std::string parent_checkpoint;  // object address
  std::string overrides;          // changed manifest keys, TOML
  std::string note;
  bool operator==(const Forked&) const = default;
};

// Steps from_step..to_step were replayed into output_file (relative to the run dir).
struct Sliced {
  std::uint64_t from_step = 0;
  std::uint64_t to_step = 0;
  std::string output_file;
  std::string sha256;  // of output_file; empty in older logs
  bool operator==(const Sliced&) const = default;
};

// Stopped on request (a signal) at step, unfinished and resumable; see events.capnp.
struct Stopped {
  std::string reason;
  std::uint64_t step = 0;
  bool operator==(const Stopped&) const = default;
};

// The flow began at step (flow time 0); see events.capnp.
struct FlowStarted {
  std::uint64_t step = 0;
  bool operator==(const FlowStarted&) const = default;
};

using EventBody = std::variant<RunCreated, Advanced, Checkpointed, ProfilesWritten, Finished,
                               Failed, Forked, Sliced, Stopped, FlowStarted>;

struct Event {
  std::uint64_t sequence = 0;     // position in the log, from 0
  std::int64_t wall_time_ns = 0;  // Unix time of the append; informational, never hashed
  EventBody body;
  bool operator==(const Event&) const = default;
};

// Short lowercase name of a record kind ("run-created", "advanced", ...).
std::string_view event_kind(const EventBody& body);

// Cap'n Proto message bytes (stream framing + segments) of one event.
std::string encode_event(const Event& event);

// Inverse of encode_event; CorruptDataError("<source>: ...") for malformed bytes or a record
// kind this build does not know.
Event decode_event(std::string_view bytes, std::string_view source);

}  // namespace chute::storage
