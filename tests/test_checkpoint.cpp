// Checkpoint codec and checkpoint objects: bitwise round trips and clear, harmless failures.
#include <catch2/catch.hpp>

#include <capnp/message.h>
#include <capnp/serialize.h>

#include <bit>
#include <cstring>
#include <utility>
#include <vector>

#include "core/digest.hpp"
#include "core/sha256.hpp"
#include "storage/checkpoint.capnp.h"
#include "storage/checkpoint.hpp"
#include "storage/errors.hpp"
#include "support/storage_fixtures.hpp"

using namespace chute;
using namespace chute::storage;
using chute::test::ScratchDir;
using chute::test::snapshot_tree;
using chute::test::varied_state;

namespace {

std::uint64_t bits(double v) {
  return std::bit_cast<std::uint64_t>(v);
}

void require_same_bits(const std::vector<core::Vec3>& a, const std::vector<core::Vec3>& b) {
  REQUIRE(a.size() == b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    for (int c = 0; c < 3; ++c) REQUIRE(bits(a[k][c]) == bits(b[k][c]));
  }
}

void require_same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  REQUIRE(a.size() == b.size());
  for (std::size_t k = 0; k < a.size(); ++k) REQUIRE(bits(a[k]) == bits(b[k]));
}

// Field by field, comparing doubles by their bits (so -0, NaN payloads etc. count).
void require_bitwise_equal(const core::State& a, const core::State& b) {
  REQUIRE(a.step == b.step);
  REQUIRE(bits(a.box.lx) == bits(b.box.lx));
  REQUIRE(bits(a.box.ly) == bits(b.box.ly));
  const auto& p = a.particles;
  const auto& q = b.particles;
  REQUIRE(p.id == q.id);
  REQUIRE(p.species == q.species);
  REQUIRE(p.frozen == q.frozen);
  require_same_bits(p.radius, q.radius);
  require_same_bits(p.mass, q.mass);
  require_same_bits(p.position, q.position);
  require_same_bits(p.velocity, q.velocity);
  require_same_bits(p.angular_velocity, q.angular_velocity);
  require_same_bits(p.force, q.force);
  require_same_bits(p.torque, q.torque);
  REQUIRE(p.image_x == q.image_x);
  REQUIRE(p.image_y == q.image_y);
  REQUIRE(a.pair_history.size() == b.pair_history.size());
  for (std::size_t k = 0; k < a.pair_history.size(); ++k) {
    REQUIRE(a.pair_history[k].id_a == b.pair_history[k].id_a);
    REQUIRE(a.pair_history[k].id_b == b.pair_history[k].id_b);
    for (int c = 0; c < 3; ++c) {
      REQUIRE(bits(a.pair_history[k].displacement[c]) == bits(b.pair_history[k].displacement[c]));
    }
  }
  REQUIRE(a.wall_history.size() == b.wall_history.size());
  for (std::size_t k = 0; k < a.wall_history.size(); ++k) {
    REQUIRE(a.wall_history[k].id == b.wall_history[k].id);
    for (int c = 0; c < 3; ++c) {
      REQUIRE(bits(a.wall_history[k].displacement[c]) == bits(b.wall_history[k].displacement[c]));
    }
  }
}

std::uint32_t le32(const std::string& bytes, std::size_t at) {
  std::uint32_t v = 0;
  for (int b = 3; b >= 0; --b) v = (v << 8) | static_cast<unsigned char>(bytes[at + b]);
  return v;
}

}  // namespace

TEST_CASE("checkpoint round trip is bitwise identical", "[storage][checkpoint]") {
  const core::State state = varied_state(300, 7);
  REQUIRE(state.pair_history.size() > 300);  // the fixture really has histories
  REQUIRE(state.wall_history.size() > 10);
  const Checkpoint original{state, state.step - 1000};

  const ByteBuffer encoded = encode_checkpoint(original);
  const std::string bytes(encoded.view());
  // Unpacked single-segment stream: header (0 = one segment, then its word count) + segment.
  REQUIRE(bytes.size() % 8 == 0);
  REQUIRE(le32(bytes, 0) == 0);
  REQUIRE(8 + 8 * std::size_t{le32(bytes, 4)} == bytes.size());
  // Exactly the struct-of-arrays layout and nothing more: 8-byte ids, radii, masses and
  // 15 vector components per particle, bytes for species and frozen, 4-byte image flags,
  // 5 words per pair history, 4 per wall history; plus the fixed structs and the one
  // counter that holds the flow start.
  const std::size_t n = state.particles.size();
  const std::size_t words = 1 + 8 + 12 + 18 * n + 2 * ((n + 7) / 8) + 2 * ((n + 1) / 2) + 3 +
                            5 * state.pair_history.size() + 2 + 4 * state.wall_history.size() + 1 +
                            2 + 2;  // the counter's struct; its name, 16 bytes with the NUL
  REQUIRE(bytes.size() == 8 + 8 * words);

  const Checkpoint back = decode_checkpoint(bytes);
  const core::State& decoded = back.state;
  require_bitwise_equal(state, decoded);
  REQUIRE(back.flow_start_step == original.flow_start_step);
  // The NaN payload and the sign of zero survived (they are the easiest to lose).
  REQUIRE(bits(decoded.particles.angular_velocity[0].x()) == 0x7FF8000000012345ull);
  REQUIRE(std::signbit(decoded.particles.velocity[0].x()));

  REQUIRE(encode_checkpoint(back).view() == bytes);
}

TEST_CASE("checkpoint encoding is deterministic and sensitive to every part",
          "[storage][checkpoint]") {
  const core::State state = varied_state(50, 11);
  const std::string bytes(encode_checkpoint({state, 0}).view());
  REQUIRE(encode_checkpoint({varied_state(50, 11), 0}).view() == bytes);

  core::State moved = state;
  moved.pair_history.back().displacement.z() += 1e-18;
  REQUIRE(encode_checkpoint({moved, 0}).view() != bytes);
  REQUIRE(encode_checkpoint({state, 1}).view() != bytes);
}

TEST_CASE("empty state round trips", "[storage][checkpoint]") {
  core::State state;
  state.step = 5;
  state.box = {3.0, 4.0};
  const Checkpoint decoded = decode_checkpoint(encode_checkpoint({state, 5}));
  require_bitwise_equal(state, decoded.state);
  REQUIRE(decoded.flow_start_step == 5);
}

TEST_CASE("encoding a state that is not canonical is refused", "[storage][checkpoint]") {
  core::State state = varied_state(20, 3);
  std::swap(state.particles.id[3], state.particles.id[4]);
  REQUIRE_THROWS_WITH(encode_checkpoint({state, 0}),
                      Catch::Contains("not strictly increasing at index 4"));

  core::State ragged = varied_state(20, 3);
  ragged.particles.torque.pop_back();
  REQUIRE_THROWS_WITH(encode_checkpoint({ragged, 0}),
                      Catch::Contains("particle arrays differ in length (19 vs 20 ids)"));

  core::State pairs = varied_state(20, 3);
  std::swap(pairs.pair_history[0].id_a, pairs.pair_history[0].id_b);
  REQUIRE_THROWS_WITH(encode_checkpoint({pairs, 0}), Catch::Contains("id_a >= id_b"));

  core::State early = varied_state(20, 3);
  REQUIRE_THROWS_WITH(encode_checkpoint({early, early.step + 1}),
                      Catch::Contains("flow start step " + std::to_string(early.step + 1) +
                                      " is after the state's step"));
}

TEST_CASE("decoding rejects bytes that are not a checkpoint", "[storage][checkpoint]") {
  const std::string bytes(encode_checkpoint({varied_state(30, 5), 0}).view());
  REQUIRE_THROWS_AS(decode_checkpoint(bytes.substr(0, bytes.size() - 3)), CorruptDataError);
  REQUIRE_THROWS_WITH(
      decode_checkpoint(bytes.substr(0, bytes.size() / 16 * 8), "checkpoint X"),
      Catch::StartsWith("checkpoint X: malformed Cap'n Proto message"));
  // A longer stream than its header declares has trailing garbage.
  REQUIRE_THROWS_WITH(decode_checkpoint(bytes + std::string(8, '\0')),
                      Catch::Contains("unexpected bytes after the end"));
}

TEST_CASE("checkpoints beyond capnp's default traversal limit decode", "[storage][checkpoint]") {
  // capnp refuses by default to traverse more than 8 Mi words (64 MiB); the reader sizes the
  // limit to the message instead, which a 10^6-particle checkpoint (~270 MB) needs.
  core::State big;
  big.box = {1.0, 1.0};
  const std::size_t n = 600000;  // about 8.5 Mi words of particle data > default 8 Mi words
  big.particles.reserve(n);
  for (std::size_t k = 0; k < n; ++k) {
    big.particles.add(k, core::Species::fine, false, 0.5, 0.5, {0.25, 0.5, double(k)});
  }
  const ByteBuffer bytes = encode_checkpoint({big, 0});
  REQUIRE(bytes.size() / 8 > 8u * 1024 * 1024);
  const core::State decoded = decode_checkpoint(bytes).state;
  REQUIRE(decoded.particles.size() == n);
  REQUIRE(decoded.particles.position[n - 1].z() == double(n - 1));
}

TEST_CASE("checkpoint objects are addressed by the hash of the uncompressed message",
          "[storage][checkpoint]") {
  ScratchDir dir;
  ObjectStore store(dir.path() / "objects");
  const core::State state = varied_state(200, 9);
  const Checkpoint checkpoint{state, 17};
  const std::string address = write_checkpoint(store, checkpoint);
  REQUIRE(address == core::sha256_hex(encode_checkpoint(checkpoint)));
  REQUIRE(store.contains(address));

  const Checkpoint back = read_checkpoint(store, address);
  require_bitwise_equal(state, back.state);
  REQUIRE(back.flow_start_step == 17);
}

TEST_CASE("damaged checkpoint objects give clear errors and leave the store untouched",
          "[storage][checkpoint]") {
  ScratchDir dir;
  ObjectStore store(dir.path() / "objects");
  const core::State state = varied_state(400, 21);
  const std::string address = write_checkpoint(store, {state, 0});
  const fs::path file = store.path_of(address);
  const std::string good = chute::test::read_file(file);
  REQUIRE(good.size() > 100);

  auto expect_failure = [&](const std::string& damaged, const std::string& problem) {
    chute::test::overwrite_file(file, damaged);
    const auto before = snapshot_tree(dir.path());
    try {
      read_checkpoint(store, address);
      FAIL("reading a damaged checkpoint succeeded");
    } catch (const CorruptDataError& e) {
      const std::string message = e.what();
      INFO(message);
      REQUIRE(message.find("checkpoint " + file.string()) == 0);
      REQUIRE(message.find(problem) != std::string::npos);
    }
    REQUIRE(snapshot_tree(dir.path()) == before);
  };

  SECTION("truncated") {
    expect_failure(good.substr(0, good.size() / 2), "zstd frame truncated");
  }
  SECTION("flipped byte") {
    std::string flipped = good;
    flipped[flipped.size() / 2] ^= 0x40;
    // zstd's own checksum or block decoding catches it before the hash is even computed.
    expect_failure(flipped, "zstd");
  }
  SECTION("content of another object") {
    ObjectStore other(dir.path() / "elsewhere");
    const std::string other_address = write_checkpoint(other, {varied_state(10, 1), 0});
    expect_failure(chute::test::read_file(other.path_of(other_address)),
                   "content hash " + other_address + " does not match address " + address);
  }
  SECTION("well-formed object that is not a checkpoint") {
    ObjectStore other(dir.path() / "elsewhere");
    const std::string not_checkpoint(64, 'x');
    const std::string other_address = other.put(not_checkpoint);
    const auto before = snapshot_tree(dir.path());
    REQUIRE_THROWS_WITH(read_checkpoint(other, other_address),
                        Catch::StartsWith("checkpoint " + other.path_of(other_address).string() +
                                          ": malformed Cap'n Proto message"));
    REQUIRE(snapshot_tree(dir.path()) == before);
  }
}

namespace {

// A small fixed state whose checkpoint bytes are pinned below.
core::State pinned_state() {
  core::State s;
  s.step = 4242;
  s.box = {12.5, 7.25};
  auto& p = s.particles;
  for (int k = 0; k < 3; ++k) {
    p.id.push_back(10 + 5 * k);
    p.species.push_back(k == 1 ? core::Species::coarse : core::Species::fine);
    p.frozen.push_back(k == 0 ? 1 : 0);
    p.radius.push_back(0.5 + k);
    p.mass.push_back(1.0 + 0.25 * k);
    p.position.push_back(core::Vec3(0.1 * k, 1.0 + k, 2.0 - k));
    p.velocity.push_back(core::Vec3(-0.5 * k, 0.125, 3.0));
    p.angular_velocity.push_back(core::Vec3(1e-3 * k, -2.0, 0.0));
    p.force.push_back(core::Vec3(9.0, -8.0 * k, 7.5));
    p.torque.push_back(core::Vec3(0.0, 1.0 / 3.0, -k));
    p.image_x.push_back(k - 1);
    p.image_y.push_back(2 * k);
  }
  s.pair_history.push_back({10, 15, core::Vec3(1e-4, -2e-4, 3e-4)});
  s.pair_history.push_back({15, 20, core::Vec3(0.0, 5e-5, -1e-5)});
  s.wall_history.push_back({20, core::Vec3(-7e-6, 0.0, 1e-6)});
  return s;
}

// The bytes of `bytes`' message with its counters replaced by `counters`.
std::string with_counters(const std::string& bytes,
                          const std::vector<std::pair<std::string, std::uint64_t>>& counters) {
  kj::Array<capnp::word> words = kj::heapArray<capnp::word>(bytes.size() / sizeof(capnp::word));
  std::memcpy(words.begin(), bytes.data(), bytes.size());
  capnp::FlatArrayMessageReader reader(words);
  capnp::MallocMessageBuilder builder;
  builder.setRoot(reader.getRoot<schema::Checkpoint>());
  auto list = builder.getRoot<schema::Checkpoint>().initCounters(counters.size());
  for (std::size_t k = 0; k < counters.size(); ++k) {
    list[k].setName(counters[k].first);
    list[k].setValue(counters[k].second);
  }
  const auto flat = capnp::messageToFlatArray(builder);
  return std::string(flat.asChars().begin(), flat.asChars().size());
}

}  // namespace

TEST_CASE("the typed flow start keeps the checkpoint bytes of earlier versions",
          "[storage][checkpoint][golden]") {
  // The address the code before storage::Checkpoint gave this state with its flow start at
  // step 4000 (then a string counter). A change here moves the object address of every
  // checkpoint: runs would stop sharing objects with the ones they were published with.
  const Checkpoint c{pinned_state(), 4000};
  REQUIRE(core::sha256_hex(encode_checkpoint(c)) ==
          "059d44477340274dc4d6b6390bac56cb5459a7b603a941f2103da96f6ea4f67d");
}

TEST_CASE("a checkpoint without its flow start, or with another counter, is refused",
          "[storage][checkpoint]") {
  const std::string good(encode_checkpoint({pinned_state(), 4000}).view());
  REQUIRE(decode_checkpoint(with_counters(good, {{"flow_start_step", 4000}})).flow_start_step ==
          4000);
  REQUIRE_THROWS_WITH(decode_checkpoint(with_counters(good, {}), "checkpoint C"),
                      Catch::StartsWith("checkpoint C: no flow start step"));
  REQUIRE_THROWS_WITH(
      decode_checkpoint(with_counters(good, {{"flow_start_step", 1}, {"profile_samples", 2}})),
      Catch::Contains("unknown counter 'profile_samples'"));
  REQUIRE_THROWS_WITH(
      decode_checkpoint(with_counters(good, {{"flow_start_step", 1}, {"flow_start_step", 2}})),
      Catch::Contains("counter 'flow_start_step' appears twice"));
  REQUIRE_THROWS_WITH(decode_checkpoint(with_counters(good, {{"flow_start_step", 4243}})),
                      Catch::Contains("flow start step 4243 is after the state's step 4242"));
}

TEST_CASE("a verified read names the object and both digests when they differ",
          "[storage][checkpoint]") {
  ScratchDir dir;
  ObjectStore store(dir.path() / "objects");
  const Checkpoint c{pinned_state(), 4000};
  const std::string address = write_checkpoint(store, c);
  const std::string digest = core::to_hex(core::state_digest(c.state));
  REQUIRE(read_verified_checkpoint(store, address, digest).flow_start_step == 4000);
  const std::string other(64, 'a');
  REQUIRE_THROWS_WITH(read_verified_checkpoint(store, address, other),
                      Catch::Equals("checkpoint " + address + " has digest " + digest +
                                    " but the event log recorded " + other));
  REQUIRE_THROWS_AS(read_verified_checkpoint(store, std::string(64, 'b'), digest), NotFoundError);
}
