// SHA-256 as lowercase hex: the address of every stored object.
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <string_view>

namespace chute::storage {

// Incremental hashing, for data that arrives in pieces.
class Sha256 {
 public:
  Sha256();
  ~Sha256();
  Sha256(const Sha256&) = delete;
  Sha256& operator=(const Sha256&) = delete;

  void update(const void* data, std::size_t size);
  void update(std::string_view bytes) { update(bytes.data(), bytes.size()); }
  // Returns the 64-character lowercase hex digest; the object is then spent.
  std::string finish_hex();

 private:
  struct Context;
  std::unique_ptr<Context> context_;
};

std::string sha256_hex(std::string_view bytes);

// True for exactly 64 lowercase hex digits, the form of every address and digest.
bool is_sha256_hex(std::string_view text);

}  // namespace chute::storage
