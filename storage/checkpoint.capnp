# Checkpoint: the complete canonical core::State of a run at one step, plus the step its
# flow began at, from which a resumed run counts its output times.
#
# Compatibility rules (read before editing):
#   * Field ordinals (@N) are never reused or renumbered, and a field's type never changes.
#     A field that is no longer needed stays in the schema, marked "retired".
#   * New fields get the next free ordinal. Old readers ignore them; new readers see their
#     default (zero / empty) in old checkpoints, so a new field's default must mean
#     "what older versions did".
#   * Bulk data are lists of primitives (structure of arrays) so encoding is a tight loop
#     and zstd sees long runs of similar bytes. Vectors are flattened x,y,z per particle:
#     entry 3k+c is component c of particle k.
#   * Particles are in increasing id order; pair histories in increasing (idA, idB) order
#     with idA < idB; wall histories in increasing id order. Equal states therefore give
#     equal messages, which is what the content-addressed object store relies on.
#
# The object store hashes the unpacked message bytes (segment table + one segment) and
# stores them zstd-compressed.

@0xc4753f1f6fecfe1e;

using Cxx = import "/capnp/c++.capnp";
$Cxx.namespace("chute::storage::schema");

struct Checkpoint {
  formatVersion @0 :UInt32;   # semantic version of this layout; currently 1
  step @1 :UInt64;            # time = step * dt
  boxLx @2 :Float64;          # periodic length in x
  boxLy @3 :Float64;          # periodic length in y
  particles @4 :Particles;
  pairHistory @5 :PairHistory;
  wallHistory @6 :WallHistory;
  counters @7 :List(Counter); # format 1: exactly one entry, "flow_start_step" (see below)
}

# One entry per particle in every list, in increasing id order.
struct Particles {
  id @0 :List(UInt64);
  species @1 :List(UInt8);        # core::Species: 0 fine, 1 coarse
  frozen @2 :List(UInt8);         # 1: never integrated (base particles), else 0
  radius @3 :List(Float64);
  mass @4 :List(Float64);
  position @5 :List(Float64);        # 3N, wrapped into the box in x and y
  velocity @6 :List(Float64);        # 3N
  angularVelocity @7 :List(Float64); # 3N
  force @8 :List(Float64);           # 3N, last evaluated total force
  torque @9 :List(Float64);          # 3N, last evaluated total torque
  imageX @10 :List(Int32);           # periodic crossings in x
  imageY @11 :List(Int32);           # periodic crossings in y
}

# Tangential springs of touching particle pairs; entry k of each list is pair k.
struct PairHistory {
  idA @0 :List(UInt64);
  idB @1 :List(UInt64);               # idA < idB
  displacement @2 :List(Float64);     # 3P, as seen by particle idA
}

# Tangential springs of particles touching the flat wall.
struct WallHistory {
  id @0 :List(UInt64);
  displacement @1 :List(Float64);     # 3W
}

# The flow start step (storage::Checkpoint::flow_start_step) is stored as the single
# Counter named "flow_start_step", as every version has written it, rather than as a field
# of its own: a new field would change the bytes, and so the object address, of every
# checkpoint from now on, and a run continued or reproduced by a newer build would no longer
# share objects with the same states stored by an older one. Decoders refuse other names.
struct Counter {
  name @0 :Text;
  value @1 :UInt64;
}
