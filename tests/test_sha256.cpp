// SHA-256: the hash behind state digests, object addresses and run ids.
#include <catch2/catch.hpp>

#include "core/sha256.hpp"

using namespace chute;

TEST_CASE("sha256 matches the FIPS 180-2 test vectors", "[core][sha256]") {
  REQUIRE(core::sha256_hex("abc") ==
          "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  REQUIRE(core::sha256_hex("") ==
          "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  core::Sha256 pieces;
  pieces.update("abcdbcdecdefdefgefghfghighijhijk");
  pieces.update("ijkljklmklmnlmnomnopnopq");
  REQUIRE(pieces.finish_hex() ==
          "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  REQUIRE(core::is_sha256_hex(core::sha256_hex("abc")));
  REQUIRE_FALSE(
      core::is_sha256_hex("BA7816BF8F01CFEA414140DE5DAE2223B00361A396177A9CB410FF61F20015AD"));
  REQUIRE_FALSE(core::is_sha256_hex("abc"));
}
