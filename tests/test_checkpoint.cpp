// Checkpoint codec and checkpoint objects: bitwise round trips and clear, harmless failures.
#include <catch2/catch.hpp>

#include <bit>
#include <cstring>

#include "core/sha256.hpp"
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
  const Counters counters{{"profile_samples", 42}, {"snapshots", 3}, {"", 0}};

  const ByteBuffer encoded = encode_checkpoint(state, counters);
  const std::string bytes(encoded.view());
  // Unpacked single-segment stream: header (0 = one segment, then its word count) + segment.
  REQUIRE(bytes.size() % 8 == 0);
  REQUIRE(le32(bytes, 0) == 0);
  REQUIRE(8 + 8 * std::size_t{le32(bytes, 4)} == bytes.size());
  // Exactly the struct-of-arrays layout and nothing more: 8-byte ids, radii, masses and
  // 15 vector components per particle, bytes for species and frozen, 4-byte image flags,
  // 5 words per pair history, 4 per wall history; plus the fixed structs and counters.
  const std::size_t n = state.particles.size();
  const std::size_t words = 1 + 8 + 12 + 18 * n + 2 * ((n + 7) / 8) + 2 * ((n + 1) / 2) + 3 +
                            5 * state.pair_history.size() + 2 + 4 * state.wall_history.size() + 1 +
                            2 * counters.size() + 5;  // names: 16 + 10 + 1 bytes, NUL included
  REQUIRE(bytes.size() == 8 + 8 * words);

  Counters decoded_counters;
  const core::State decoded = decode_checkpoint(bytes, &decoded_counters);
  require_bitwise_equal(state, decoded);
  REQUIRE(decoded_counters == counters);
  // The NaN payload and the sign of zero survived (they are the easiest to lose).
  REQUIRE(bits(decoded.particles.angular_velocity[0].x()) == 0x7FF8000000012345ull);
  REQUIRE(std::signbit(decoded.particles.velocity[0].x()));

  REQUIRE(encode_checkpoint(decoded, decoded_counters).view() == bytes);
}

TEST_CASE("checkpoint encoding is deterministic and sensitive to every part",
          "[storage][checkpoint]") {
  const core::State state = varied_state(50, 11);
  const std::string bytes(encode_checkpoint(state).view());
  REQUIRE(encode_checkpoint(varied_state(50, 11)).view() == bytes);

  core::State moved = state;
  moved.pair_history.back().displacement.z() += 1e-18;
  REQUIRE(encode_checkpoint(moved).view() != bytes);
  REQUIRE(encode_checkpoint(state, {{"profile_samples", 1}}).view() != bytes);
}

TEST_CASE("empty state round trips", "[storage][checkpoint]") {
  core::State state;
  state.step = 5;
  state.box = {3.0, 4.0};
  Counters counters{{"x", 1}};
  const core::State decoded = decode_checkpoint(encode_checkpoint(state), &counters);
  require_bitwise_equal(state, decoded);
  REQUIRE(counters.empty());
}

TEST_CASE("encoding a state that is not canonical is refused", "[storage][checkpoint]") {
  core::State state = varied_state(20, 3);
  std::swap(state.particles.id[3], state.particles.id[4]);
  REQUIRE_THROWS_WITH(encode_checkpoint(state),
                      Catch::Contains("not strictly increasing at index 4"));

  core::State ragged = varied_state(20, 3);
  ragged.particles.torque.pop_back();
  REQUIRE_THROWS_WITH(encode_checkpoint(ragged),
                      Catch::Contains("particle arrays differ in length (19 vs 20 ids)"));

  core::State pairs = varied_state(20, 3);
  std::swap(pairs.pair_history[0].id_a, pairs.pair_history[0].id_b);
  REQUIRE_THROWS_WITH(encode_checkpoint(pairs), Catch::Contains("id_a >= id_b"));
}

TEST_CASE("decoding rejects bytes that are not a checkpoint", "[storage][checkpoint]") {
  const std::string bytes(encode_checkpoint(varied_state(30, 5)).view());
  REQUIRE_THROWS_AS(decode_checkpoint(bytes.substr(0, bytes.size() - 3)), CorruptDataError);
  REQUIRE_THROWS_WITH(
      decode_checkpoint(bytes.substr(0, bytes.size() / 16 * 8), nullptr, "checkpoint X"),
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
  const ByteBuffer bytes = encode_checkpoint(big);
  REQUIRE(bytes.size() / 8 > 8u * 1024 * 1024);
  const core::State decoded = decode_checkpoint(bytes);
  REQUIRE(decoded.particles.size() == n);
  REQUIRE(decoded.particles.position[n - 1].z() == double(n - 1));
}

TEST_CASE("checkpoint objects are addressed by the hash of the uncompressed message",
          "[storage][checkpoint]") {
  ScratchDir dir;
  ObjectStore store(dir.path() / "objects");
  const core::State state = varied_state(200, 9);
  const Counters counters{{"profile_samples", 17}};
  const std::string address = write_checkpoint(store, state, counters);
  REQUIRE(address == core::sha256_hex(encode_checkpoint(state, counters)));
  REQUIRE(store.contains(address));

  Counters read_counters;
  require_bitwise_equal(state, read_checkpoint(store, address, &read_counters));
  REQUIRE(read_counters == counters);
}

TEST_CASE("damaged checkpoint objects give clear errors and leave the store untouched",
          "[storage][checkpoint]") {
  ScratchDir dir;
  ObjectStore store(dir.path() / "objects");
  const core::State state = varied_state(400, 21);
  const std::string address = write_checkpoint(store, state);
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
    const std::string other_address = write_checkpoint(other, varied_state(10, 1));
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
