// storage/bundle_format: entries round-trip, and any changed, missing or added byte is
// refused before an entry is handed on.
#include <catch2/catch.hpp>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "storage/bundle_format.hpp"
#include "storage/errors.hpp"
#include "support/storage_fixtures.hpp"

using namespace chute;
using Catch::Matchers::Contains;
using chute::test::ScratchDir;

namespace {

// Writes a file whole (a new one or over an old one).
void write_bytes(const std::filesystem::path& file, const std::string& bytes) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out << bytes;
  REQUIRE(out.good());
}

using Entries = std::vector<std::pair<std::string, std::string>>;

Entries read_all(const std::filesystem::path& file) {
  Entries out;
  storage::read_bundle(
      file, [&](const std::string& n, std::string c) { out.emplace_back(n, std::move(c)); });
  return out;
}

const Entries kEntries = {{"manifest", "chute canonical manifest v1\n"},
                          {"events.log", std::string("\0\1\2\3binary", 10)},
                          {"objects/" + std::string(64, 'c'), std::string(300, 'x')},
                          {"slices/1-2.h5", ""}};

}  // namespace

TEST_CASE("a bundle returns its entries in order, byte for byte", "[bundle]") {
  ScratchDir dir;
  const auto file = dir.path() / "b.bundle";
  storage::BundleWriter w(file);
  for (const auto& [n, c] : kEntries) w.add(n, c);
  REQUIRE_FALSE(std::filesystem::exists(file));  // published only by commit
  w.commit();
  REQUIRE(read_all(file) == kEntries);
}

TEST_CASE("a bundle with any one byte changed, cut short or extended is refused", "[bundle]") {
  ScratchDir dir;
  const auto file = dir.path() / "b.bundle";
  {
    storage::BundleWriter w(file);
    for (const auto& [n, c] : kEntries) w.add(n, c);
    w.commit();
  }
  const std::string good = test::read_file(file);
  const auto bad = dir.path() / "bad.bundle";
  for (std::size_t at = 0; at < good.size(); ++at) {
    std::string b = good;
    b[at] = static_cast<char>(b[at] ^ 0x01);
    write_bytes(bad, b);
    bool delivered = false;
    INFO("byte " << at);
    REQUIRE_THROWS_AS(
        storage::read_bundle(bad, [&](const std::string&, std::string) { delivered = true; }),
        storage::CorruptDataError);
    REQUIRE_FALSE(delivered);
  }
  write_bytes(bad, good.substr(0, good.size() - 1));
  REQUIRE_THROWS_WITH(read_all(bad), Contains("bad.bundle"));
  write_bytes(bad, good + "x");
  REQUIRE_THROWS_AS(read_all(bad), storage::CorruptDataError);
  write_bytes(bad, "");
  REQUIRE_THROWS_WITH(read_all(bad), Contains("too short"));
}

TEST_CASE("bundle entry names are relative paths without hidden or parent parts", "[bundle]") {
  for (const char* ok : {"manifest", "objects/ab", "slices/1-2.h5"})
    REQUIRE(storage::is_valid_bundle_name(ok));
  for (const char* bad : {"", "/etc/passwd", "../x", "a/../b", "a//b", ".hidden", "a/", "a\\b"})
    REQUIRE_FALSE(storage::is_valid_bundle_name(bad));
  ScratchDir dir;
  storage::BundleWriter w(dir.path() / "b");
  REQUIRE_THROWS_AS(w.add("../escape", "x"), std::invalid_argument);
}
