// Checkpoint codec: a run's state and time base <-> the bytes of a Cap'n Proto message
// (storage/checkpoint.capnp), and storing those bytes as a content-addressed object.
//
// Encoding is deterministic: equal checkpoints give equal bytes, so equal states get equal
// object addresses. Decoding restores every field bit for bit.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "core/state.hpp"
#include "storage/byte_buffer.hpp"
#include "storage/object_store.hpp"

namespace chute::storage {

// What a run is continued from: its complete state at one step, and the step its flow began
// at (the settled, tilted start; a fork's is its parent's). Every output time is counted
// from it: flow time = (step - flow_start_step) * dt (provenance/run/run_schedule.hpp).
struct Checkpoint {
  core::State state;
  std::uint64_t flow_start_step = 0;  // <= state.step
};

// The message bytes: the unpacked Cap'n Proto stream framing (segment table) followed by
// its single segment; what the object store hashes. Every particle array must have one
// entry per id, and state must be canonical (State::canonicalize): particles in strictly
// increasing id order, pair histories strictly increasing in (id_a, id_b) with
// id_a < id_b, wall histories strictly increasing in id; a flow start after the state's
// step is refused too (std::invalid_argument).
ByteBuffer encode_checkpoint(const Checkpoint& checkpoint);

// Inverse of encode_checkpoint. Throws CorruptDataError("<source>: <problem>") for bytes that
// are not a well-formed checkpoint, including one that breaks the canonical ordering or
// lacks its flow start.
Checkpoint decode_checkpoint(std::string_view bytes, std::string_view source = "checkpoint");

// Encodes and puts into the store; returns the object address.
std::string write_checkpoint(ObjectStore& store, const Checkpoint& checkpoint);

// Gets (verifying the hash), then decodes. Errors name the object's file.
Checkpoint read_checkpoint(const ObjectStore& store, std::string_view address);

// The one way a stored checkpoint is restored: read_checkpoint, then the state's digest
// compared with the one the event log recorded for it. Throws CorruptDataError naming the
// object and both digests if they differ (NotFoundError if the object is absent).
Checkpoint read_verified_checkpoint(const ObjectStore& store, std::string_view address,
                                    std::string_view recorded_digest);

}  // namespace chute::storage
