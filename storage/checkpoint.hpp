// Checkpoint codec: core::State (plus output counters) <-> the bytes of a Cap'n Proto
// message (storage/checkpoint.capnp), and storing those bytes as a content-addressed object.
//
// Encoding is deterministic: equal states and counters give equal bytes, so equal states
// get equal object addresses. Decoding restores every field bit for bit.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <string_view>

#include "core/state.hpp"
#include "storage/byte_buffer.hpp"
#include "storage/object_store.hpp"

namespace chute::storage {

// Output bookkeeping a resumed run needs (next profile index, snapshots written, ...).
using Counters = std::map<std::string, std::uint64_t>;

// The message bytes: the unpacked Cap'n Proto stream framing (segment table) followed by
// its single segment; what the object store hashes. Every particle array must have one
// entry per id, and state must be canonical (State::canonicalize): particles in strictly
// increasing id order, pair histories strictly increasing in (id_a, id_b) with
// id_a < id_b, wall histories strictly increasing in id; otherwise std::invalid_argument.
ByteBuffer encode_checkpoint(const core::State& state, const Counters& counters = {});

// Inverse of encode_checkpoint. Throws CorruptDataError("<source>: <problem>") for bytes that
// are not a well-formed checkpoint, including one that breaks the canonical ordering.
// counters, if given, receives the stored counters.
core::State decode_checkpoint(std::string_view bytes, Counters* counters = nullptr,
                              std::string_view source = "checkpoint");

// Encodes and puts into the store; returns the object address.
std::string write_checkpoint(ObjectStore& store, const core::State& state,
                             const Counters& counters = {});

// Gets (verifying the hash), then decodes. Errors name the object's file.
core::State read_checkpoint(const ObjectStore& store, std::string_view address,
                            Counters* counters = nullptr);

}  // namespace chute::storage
