#include "storage/checkpoint.hpp"

#include <capnp/dynamic.h>
#include <capnp/message.h>
#include <capnp/serialize.h>
#include <kj/exception.h>

#include <algorithm>
#include <cstring>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <vector>

#include "core/digest.hpp"
#include "core/particle_fields.hpp"
#include "storage/checkpoint.capnp.h"
#include "storage/errors.hpp"

namespace chute::storage {
namespace {

constexpr std::uint32_t kFormatVersion = 1;

// Format 1 stores the flow start as the single entry of the counters list under this name
// (checkpoint.capnp). It stays a list entry, not a field of its own, so that the bytes, and
// hence the object address, of every checkpoint are what earlier versions wrote for the
// same state: a run continued or reproduced by this build shares their objects. Only this
// file knows the name.
constexpr std::string_view kFlowStartName = "flow_start_step";
constexpr std::size_t kWordBytes = sizeof(capnp::word);
// A list pointer holds a 29-bit element count.
constexpr std::size_t kMaxListElements = (std::size_t{1} << 29) - 1;

template <class T>
constexpr std::size_t struct_words() {
  return T::_capnpPrivate::dataWordSize + T::_capnpPrivate::pointerCount;
}

std::size_t list_words(std::size_t elements, std::size_t element_bytes) {
  return (elements * element_bytes + kWordBytes - 1) / kWordBytes;
}

// Exact size of the single segment the encoder builds, so the builder can write straight
// into the output buffer (no second segment, no copy). If this ever disagrees with what
// capnp allocates, encode_checkpoint notices and takes the slower copying path.
std::size_t message_words(const core::State& s) {
  const std::size_t n = s.particles.size();
  const std::size_t p = s.pair_history.size();
  const std::size_t w = s.wall_history.size();
  std::size_t words = 1 + struct_words<schema::Checkpoint>();
  words += struct_words<schema::Particles>();
  core::for_each_field_of<core::codec::checkpoint>([&](const auto& f) {
    using Stored = core::Stored<typename std::remove_cvref_t<decltype(f)>::value_type>;
    words += list_words(Stored::components * n, sizeof(typename Stored::type));
  });
  words += struct_words<schema::PairHistory>() + 2 * list_words(p, 8) + list_words(3 * p, 8);
  words += struct_words<schema::WallHistory>() + list_words(w, 8) + list_words(3 * w, 8);
  words += 1 + struct_words<schema::Counter>() + list_words(kFlowStartName.size() + 1, 1);
  return words;
}

void require_consistent(const core::State& s) {
  const auto& p = s.particles;
  const std::size_t n = p.size();
  core::for_each_field([&](const auto& f) {
    const std::size_t size = f.of(p).size();
    if (size != n) {
      throw std::invalid_argument("encode_checkpoint: particle arrays differ in length (" +
                                  std::to_string(size) + " vs " + std::to_string(n) + " ids)");
    }
  });
}

void require_canonical(const core::State& s) {
  const auto& ids = s.particles.id;
  for (std::size_t k = 1; k < ids.size(); ++k) {
    if (ids[k] <= ids[k - 1]) {
      throw std::invalid_argument(
          "encode_checkpoint: particle ids not strictly increasing at index " + std::to_string(k) +
          " (call State::canonicalize)");
    }
  }
  for (std::size_t k = 0; k < s.pair_history.size(); ++k) {
    const auto& h = s.pair_history[k];
    if (h.id_a >= h.id_b) {
      throw std::invalid_argument("encode_checkpoint: pair history " + std::to_string(k) +
                                  " has id_a >= id_b");
    }
    if (k > 0) {
      const auto& g = s.pair_history[k - 1];
      if (!(g.id_a < h.id_a || (g.id_a == h.id_a && g.id_b < h.id_b))) {
        throw std::invalid_argument(
            "encode_checkpoint: pair histories not strictly increasing at " + std::to_string(k) +
            " (call State::canonicalize)");
      }
    }
  }
  for (std::size_t k = 1; k < s.wall_history.size(); ++k) {
    if (s.wall_history[k].id <= s.wall_history[k - 1].id) {
      throw std::invalid_argument("encode_checkpoint: wall histories not strictly increasing at " +
                                  std::to_string(k) + " (call State::canonicalize)");
    }
  }
}

void require_list_size(std::size_t n, const char* what) {
  if (n > kMaxListElements) {
    throw std::invalid_argument(std::string("encode_checkpoint: too many entries in ") + what +
                                " for one Cap'n Proto list: " + std::to_string(n));
  }
}

// A particle field's list: the schema field the table names (core/particle_fields.hpp),
// found by name through capnp's reflection and then filled as the typed list it is, so the
// loop is the same tight one as with the generated setter. Vectors are flattened x, y, z.
// The lists are allocated in table order, which is the schema's order: the message's
// bytes, and so the checkpoint's address, depend on that order.
// (kj::StringPtr wants the NUL after the name: the table's names are whole literals.)
template <class T>
void fill(capnp::DynamicStruct::Builder particles, const core::Field<T>& f,
          const std::vector<T>& values) {
  using Stored = core::Stored<T>;
  using S = typename Stored::type;
  auto list = particles
                  .init(kj::StringPtr(f.checkpoint.data(), f.checkpoint.size()),
                        static_cast<unsigned>(Stored::components * values.size()))
                  .template as<capnp::List<S>>();
  for (std::size_t k = 0; k < values.size(); ++k) {
    if constexpr (Stored::components == 3) {
      list.set(3 * k, values[k].x());
      list.set(3 * k + 1, values[k].y());
      list.set(3 * k + 2, values[k].z());
    } else {
      list.set(k, static_cast<S>(values[k]));
    }
  }
}

void build(schema::Checkpoint::Builder root, const core::State& s, std::uint64_t flow_start) {
  const auto& pa = s.particles;
  root.setFormatVersion(kFormatVersion);
  root.setStep(s.step);
  root.setBoxLx(s.box.lx);
  root.setBoxLy(s.box.ly);

  // Lists are initialised in schema order, depth first, so the layout is a pure function
  // of the state.
  const capnp::DynamicStruct::Builder p = capnp::toDynamic(root.initParticles());
  core::for_each_field_of<core::codec::checkpoint>([&](const auto& f) { fill(p, f, f.of(pa)); });

  const std::size_t np = s.pair_history.size();
  auto pairs = root.initPairHistory();
  auto id_a = pairs.initIdA(np);
  auto id_b = pairs.initIdB(np);
  for (std::size_t k = 0; k < np; ++k) {
    id_a.set(k, s.pair_history[k].id_a);
    id_b.set(k, s.pair_history[k].id_b);
  }
  auto pair_disp = pairs.initDisplacement(3 * np);
  for (std::size_t k = 0; k < np; ++k) {
    const core::Vec3& d = s.pair_history[k].displacement;
    pair_disp.set(3 * k, d.x());
    pair_disp.set(3 * k + 1, d.y());
    pair_disp.set(3 * k + 2, d.z());
  }

  const std::size_t nw = s.wall_history.size();
  auto walls = root.initWallHistory();
  auto wall_id = walls.initId(nw);
  for (std::size_t k = 0; k < nw; ++k) wall_id.set(k, s.wall_history[k].id);
  auto wall_disp = walls.initDisplacement(3 * nw);
  for (std::size_t k = 0; k < nw; ++k) {
    const core::Vec3& d = s.wall_history[k].displacement;
    wall_disp.set(3 * k, d.x());
    wall_disp.set(3 * k + 1, d.y());
    wall_disp.set(3 * k + 2, d.z());
  }

  auto list = root.initCounters(1);
  list[0].setName(kj::StringPtr(kFlowStartName.data(), kFlowStartName.size()));
  list[0].setValue(flow_start);
}

// Builds the message directly in caller-owned, zeroed memory. (capnp's MallocMessageBuilder
// can also take a first segment, but zeroes it again on destruction for reuse, which would
// wipe the finished message.) Should the size estimate be short, further segments come
// from the heap and the caller flattens.
class InPlaceBuilder final : public capnp::MessageBuilder {
 public:
  explicit InPlaceBuilder(kj::ArrayPtr<capnp::word> first) : first_(first) {}

  kj::ArrayPtr<capnp::word> allocateSegment(unsigned minimum_words) override {
    if (!first_used_ && minimum_words <= first_.size()) {
      first_used_ = true;
      return first_;
    }
    const std::size_t words = std::max<std::size_t>(minimum_words, std::size_t{1} << 16);
    extra_.emplace_back(new capnp::word[words]());  // value-initialised: zeroed
    return kj::arrayPtr(extra_.back().get(), words);
  }

 private:
  kj::ArrayPtr<capnp::word> first_;
  bool first_used_ = false;
  std::vector<std::unique_ptr<capnp::word[]>> extra_;
};

void put_le32(char* out, std::uint32_t v) {
  for (int b = 0; b < 4; ++b) out[b] = static_cast<char>((v >> (8 * b)) & 0xFFu);
}

// ---- decoding ----

class Decoder {
 public:
  explicit Decoder(std::string_view source) : source_(source) {}

  [[noreturn]] void fail(const std::string& problem) const {
    throw CorruptDataError(std::string(source_) + ": " + problem);
  }

  void expect_size(std::size_t actual, std::size_t expected, const char* what) const {
    if (actual != expected) {
      fail(std::string(what) + " has " + std::to_string(actual) + " entries, expected " +
           std::to_string(expected));
    }
  }

  // The list of field f (read once: the traversal limit counts every visit). The first
  // field, id, gives the particle count n that every other list must have.
  template <class T>
  void copy_field(capnp::DynamicStruct::Reader particles, const core::Field<T>& f,
                  std::vector<T>& out, std::optional<std::size_t>& n) const {
    using Stored = core::Stored<T>;
    auto list = particles.get(kj::StringPtr(f.checkpoint.data(), f.checkpoint.size()))
                    .template as<capnp::List<typename Stored::type>>();
    if (!n) n = list.size() / Stored::components;
    std::string what = "particle " + std::string(f.name) + " list";
    std::replace(what.begin(), what.end(), '_', ' ');
    expect_size(list.size(), Stored::components * *n, what.c_str());
    out.resize(*n);
    for (std::size_t k = 0; k < *n; ++k) {
      if constexpr (Stored::components == 3) {
        out[k] = core::Vec3(list[3 * k], list[3 * k + 1], list[3 * k + 2]);
      } else {
        out[k] = static_cast<T>(list[k]);
      }
    }
  }

  Checkpoint decode(schema::Checkpoint::Reader root) const {
    if (root.getFormatVersion() != kFormatVersion) {
      fail("unsupported checkpoint format version " + std::to_string(root.getFormatVersion()) +
           " (this build reads version " + std::to_string(kFormatVersion) + ")");
    }
    core::State s;
    s.step = root.getStep();
    s.box.lx = root.getBoxLx();
    s.box.ly = root.getBoxLy();
    decode_particles(root.getParticles(), s.particles);
    decode_pair_history(root.getPairHistory(), s.pair_history);
    decode_wall_history(root.getWallHistory(), s.wall_history);
    const std::uint64_t flow_start = decode_flow_start(root.getCounters());
    if (flow_start > s.step)
      fail("flow start step " + std::to_string(flow_start) + " is after the state's step " +
           std::to_string(s.step));
    return {std::move(s), flow_start};
  }

  template <class Reader>
  void decode_particles(Reader p, core::Particles& pa) const {
    std::optional<std::size_t> count;
    const capnp::DynamicStruct::Reader dyn = capnp::toDynamic(p);
    core::for_each_field_of<core::codec::checkpoint>(
        [&](const auto& f) { copy_field(dyn, f, f.of(pa), count); });
    const std::size_t n = *count;
    // the values a uint8 list can hold that are no species or no flag
    for (std::size_t k = 0; k < n; ++k) {
      const auto v = static_cast<std::uint8_t>(pa.species[k]);
      if (v > static_cast<std::uint8_t>(core::Species::coarse)) {
        fail("particle " + std::to_string(pa.id[k]) + " has unknown species " + std::to_string(v));
      }
      if (pa.frozen[k] > 1)
        fail("particle " + std::to_string(pa.id[k]) + " has frozen flag " +
             std::to_string(pa.frozen[k]) + ", expected 0 or 1");
    }
    for (std::size_t k = 1; k < n; ++k) {
      if (pa.id[k] <= pa.id[k - 1])
        fail("particle ids not strictly increasing at index " + std::to_string(k));
    }
  }

  template <class Reader>
  void decode_pair_history(Reader pairs, std::vector<core::PairHistory>& out) const {
    auto id_a = pairs.getIdA();
    auto id_b = pairs.getIdB();
    auto pair_disp = pairs.getDisplacement();
    const std::size_t np = id_a.size();
    expect_size(id_b.size(), np, "pair history idB list");
    expect_size(pair_disp.size(), 3 * np, "pair history displacement list");
    out.resize(np);
    for (std::size_t k = 0; k < np; ++k) {
      auto& h = out[k];
      h.id_a = id_a[k];
      h.id_b = id_b[k];
      h.displacement = core::Vec3(pair_disp[3 * k], pair_disp[3 * k + 1], pair_disp[3 * k + 2]);
      if (h.id_a >= h.id_b) fail("pair history " + std::to_string(k) + " has idA >= idB");
      if (k > 0) {
        const auto& g = out[k - 1];
        if (!(g.id_a < h.id_a || (g.id_a == h.id_a && g.id_b < h.id_b))) {
          fail("pair histories not strictly increasing at index " + std::to_string(k));
        }
      }
    }
  }

  template <class Reader>
  void decode_wall_history(Reader walls, std::vector<core::WallHistory>& out) const {
    auto wall_id = walls.getId();
    auto wall_disp = walls.getDisplacement();
    const std::size_t nw = wall_id.size();
    expect_size(wall_disp.size(), 3 * nw, "wall history displacement list");
    out.resize(nw);
    for (std::size_t k = 0; k < nw; ++k) {
      auto& h = out[k];
      h.id = wall_id[k];
      h.displacement = core::Vec3(wall_disp[3 * k], wall_disp[3 * k + 1], wall_disp[3 * k + 2]);
      if (k > 0 && h.id <= out[k - 1].id) {
        fail("wall histories not strictly increasing at index " + std::to_string(k));
      }
    }
  }

  // Every checkpoint any version wrote has exactly one counter: the flow start.
  template <class Reader>
  std::uint64_t decode_flow_start(Reader counters) const {
    std::optional<std::uint64_t> flow_start;
    for (auto c : counters) {
      auto stored_name = c.getName();
      std::string name(stored_name.begin(), stored_name.size());
      if (name != kFlowStartName) fail("unknown counter '" + name + "'");
      if (flow_start) fail("counter '" + name + "' appears twice");
      flow_start = c.getValue();
    }
    if (!flow_start) fail("no flow start step (counter '" + std::string(kFlowStartName) + "')");
    return *flow_start;
  }

 private:
  std::string_view source_;
};

}  // namespace

ByteBuffer encode_checkpoint(const Checkpoint& checkpoint) {
  const core::State& state = checkpoint.state;
  if (checkpoint.flow_start_step > state.step)
    throw std::invalid_argument("encode_checkpoint: flow start step " +
                                std::to_string(checkpoint.flow_start_step) +
                                " is after the state's step " + std::to_string(state.step));
  require_consistent(state);
  require_canonical(state);
  require_list_size(3 * state.particles.size(), "particle vectors");
  require_list_size(3 * state.pair_history.size(), "pair histories");
  require_list_size(3 * state.wall_history.size(), "wall histories");

  const std::size_t words = message_words(state);
  if (words > std::numeric_limits<std::uint32_t>::max()) {
    throw std::invalid_argument("encode_checkpoint: state too large for one message segment");
  }
  // Stream framing for a one-segment message: (segment count - 1) = 0, then the segment's
  // size in words, both little-endian uint32. The segment itself follows, built in place;
  // capnp requires the space to start zeroed, which a fresh ByteBuffer is.
  ByteBuffer bytes(kWordBytes * (1 + words));
  auto* segment = reinterpret_cast<capnp::word*>(bytes.data() + kWordBytes);
  if (reinterpret_cast<std::uintptr_t>(segment) % alignof(capnp::word) != 0) {
    throw std::logic_error("encode_checkpoint: buffer not word-aligned");
  }
  InPlaceBuilder message(kj::arrayPtr(segment, words));
  build(message.initRoot<schema::Checkpoint>(), state, checkpoint.flow_start_step);

  auto segments = message.getSegmentsForOutput();
  if (segments.size() == 1 && segments[0].begin() == segment && segments[0].size() == words) {
    put_le32(bytes.data(), 0);
    put_le32(bytes.data() + 4, static_cast<std::uint32_t>(words));
    return bytes;
  }
  // Size estimate was off: fall back to capnp's own flattening (same message content).
  kj::Array<capnp::word> flat = capnp::messageToFlatArray(segments);
  ByteBuffer copy(flat.asChars().size());
  std::memcpy(copy.data(), flat.asChars().begin(), copy.size());
  return copy;
}

Checkpoint decode_checkpoint(std::string_view bytes, std::string_view source) {
  Decoder decoder(source);
  if (bytes.size() < kWordBytes || bytes.size() % kWordBytes != 0) {
    decoder.fail("message of " + std::to_string(bytes.size()) +
                 " bytes is not a whole number of 8-byte words");
  }
  // Cap'n Proto reads words in place and needs them aligned; copy only if they are not.
  // (An array, not a std::vector: capnp::word cannot be moved, which clang's libstdc++
  // checks in vector::resize.)
  std::unique_ptr<capnp::word[]> aligned_copy;
  const capnp::word* words = reinterpret_cast<const capnp::word*>(bytes.data());
  if (reinterpret_cast<std::uintptr_t>(bytes.data()) % alignof(capnp::word) != 0) {
    aligned_copy.reset(new capnp::word[bytes.size() / kWordBytes]);
    std::memcpy(aligned_copy.get(), bytes.data(), bytes.size());
    words = aligned_copy.get();
  }
  const std::size_t word_count = bytes.size() / kWordBytes;
  capnp::ReaderOptions options;
  // Sized to this message (each word is visited once; slack for small structs), rather than
  // capnp's 64 MiB default that a 10^6-particle checkpoint exceeds.
  options.traversalLimitInWords = 2 * word_count + 1024;
  try {
    capnp::FlatArrayMessageReader reader(kj::arrayPtr(words, word_count), options);
    if (reader.getEnd() != words + word_count) {
      decoder.fail("unexpected bytes after the end of the message");
    }
    return decoder.decode(reader.getRoot<schema::Checkpoint>());
  } catch (const kj::Exception& e) {
    decoder.fail("malformed Cap'n Proto message: " + std::string(e.getDescription().cStr()));
  }
}

std::string write_checkpoint(ObjectStore& store, const Checkpoint& checkpoint) {
  return store.put(encode_checkpoint(checkpoint));
}

Checkpoint read_checkpoint(const ObjectStore& store, std::string_view address) {
  const ByteBuffer bytes = store.get(address, "checkpoint");
  return decode_checkpoint(bytes, "checkpoint " + store.path_of(address).string());
}

Checkpoint read_verified_checkpoint(const ObjectStore& store, std::string_view address,
                                    std::string_view recorded_digest) {
  Checkpoint c = read_checkpoint(store, address);
  const std::string digest = core::to_hex(core::state_digest(c.state));
  if (digest != recorded_digest)
    throw CorruptDataError("checkpoint " + std::string(address) + " has digest " + digest +
                           " but the event log recorded " + std::string(recorded_digest));
  return c;
}

}  // namespace chute::storage
