# Event log records: one Event per frame of runs/<id>/events.log.
#
# Compatibility rules (read before editing):
#   * Field ordinals (@N) and union member ordinals are never reused or renumbered, and a
#     field's type never changes. Retired fields stay, marked "retired".
#   * New record kinds are new union members with the next free ordinal; an old reader
#     sees them as an unknown kind and reports that instead of guessing.
#   * Digests and object addresses are lowercase SHA-256 hex (64 characters).
#
# The wall-clock time is informational only and never part of any hash.

@0x94e5acc3b051e3af;

using Cxx = import "/capnp/c++.capnp";
$Cxx.namespace("chute::storage::schema");

struct Event {
  sequence @0 :UInt64;        # 0 for the first record of a log, then +1 per record
  wallTimeNs @1 :Int64;       # nanoseconds since the Unix epoch, UTC, when appended
  union {
    runCreated @2 :RunCreated;
    advanced @3 :Advanced;
    checkpointed @4 :Checkpointed;
    profilesWritten @5 :ProfilesWritten;
    finished @6 :Finished;
    failed @7 :Failed;
    forked @8 :Forked;
    sliced @9 :Sliced;
    stopped @10 :Stopped;
    flowStarted @11 :FlowStarted;
  }
}

# The first record of every run.
struct RunCreated {
  runId @0 :Text;             # hash of the canonical manifest
  manifest @1 :Text;          # canonical manifest text
}

# The run was simulated from one step to another; digest is the state at toStep.
struct Advanced {
  fromStep @0 :UInt64;
  toStep @1 :UInt64;
  digest @2 :Text;
  # MPI ranks and OpenMP threads that computed the segment (0: not recorded, older logs).
  # The bits do not depend on them; they say where the time went.
  ranks @3 :UInt32;
  threads @4 :UInt32;
  # Over several ranks, what the segment's exchanges cost, summed over the ranks (0 on one
  # process and in older logs): point-to-point messages, bytes sent to other ranks, and
  # nanoseconds spent in communication. They count from the previous record of the same
  # process (its start, for the first), and like ranks and threads never touch the bits.
  messages @5 :UInt64;
  exchangeBytes @6 :UInt64;
  commNanoseconds @7 :UInt64;
  # The build that computed the segment: its commit's first 12 hex digits, "-dirty" if built
  # from a modified tree (empty in older logs). A run keeps the id of the build that created
  # it; one resumed by a later build (same bits, as the tests promise) says so here.
  build @8 :Text;
}

# The state at step (with that digest) was stored as the object at address.
struct Checkpointed {
  step @0 :UInt64;
  digest @1 :Text;
  address @2 :Text;
  profilesSha256 @3 :Text;    # SHA-256 of runs/<id>/profiles.h5 as published with this
                              # checkpoint (every sample up to step); "" in older logs
}

# Profile samples covering [fromStep, toStep] (times fromTime..toTime) were appended to
# file (relative to the run directory).
struct ProfilesWritten {
  fromStep @0 :UInt64;
  toStep @1 :UInt64;
  fromTime @2 :Float64;
  toTime @3 :Float64;
  file @4 :Text;
  sha256 @5 :Text;            # SHA-256 of the finished file; "" in older logs
}

# The run reached its planned end.
struct Finished {
  step @0 :UInt64;
  digest @1 :Text;
}

# The run stopped with an error at step.
struct Failed {
  reason @0 :Text;
  step @1 :UInt64;
}

# This run starts from another run's checkpoint with changed parameters.
struct Forked {
  parentRunId @0 :Text;
  parentStep @1 :UInt64;
  parentCheckpoint @2 :Text;  # object address of the parent's checkpoint
  overrides @3 :Text;         # the changed manifest keys, as TOML
  note @4 :Text;              # free text from the user
}

# Steps fromStep..toStep were replayed and written to outputFile (relative to the run
# directory).
struct Sliced {
  fromStep @0 :UInt64;
  toStep @1 :UInt64;
  outputFile @2 :Text;
  sha256 @3 :Text;            # SHA-256 of outputFile; "" in older logs
}

# The flow began at step: the pile settled and was tilted, or a data file's start was taken,
# or (a fork) the parent's flow began there. Every flow time of the run is counted from it:
# t = (step - this step) * dt. Written before the run's first checkpoint. Logs written before
# this record existed lack it; storage/flow_start.hpp reads their flow start another way.
struct FlowStarted {
  step @0 :UInt64;
}

# The run stopped on request (a signal: Ctrl-C, a scheduler's time limit, a shutdown) at
# step, unfinished and resumable. If the flow had begun, a checkpoint of step is recorded
# just before this record; a stop while settling leaves none, and a resume starts the run
# over, which gives the same bits.
struct Stopped {
  reason @0 :Text;            # e.g. "SIGTERM"
  step @1 :UInt64;
}
