// Appending plain values to a byte string and reading them back, for the messages between
// ranks. Values travel as their exact bytes (both ends are the same build on the same kind
// of machine), so a position received is bit for bit the position sent.
#pragma once

#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "core/state.hpp"

namespace chute::core {

class BytePacker {
 public:
  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    out_.append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  void put(const Vec3& v) {
    put(v.x());
    put(v.y());
    put(v.z());
  }
  void put_bytes(const std::string& s) {
    put<std::uint64_t>(s.size());
    out_ += s;
  }
  std::string& str() { return out_; }

 private:
  std::string out_;
};

class ByteReader {
 public:
  explicit ByteReader(const std::string& in) : in_(in) {}
  template <class T>
  T get() {
    static_assert(std::is_trivially_copyable_v<T>);
    if (in_.size() - at_ < sizeof(T)) throw std::runtime_error("truncated message between ranks");
    T v;
    std::memcpy(&v, in_.data() + at_, sizeof(T));
    at_ += sizeof(T);
    return v;
  }
  Vec3 vec() {
    const double x = get<double>(), y = get<double>(), z = get<double>();
    return Vec3(x, y, z);
  }
  std::string bytes() {
    const auto n = get<std::uint64_t>();
    if (in_.size() - at_ < n) throw std::runtime_error("truncated message between ranks");
    std::string s = in_.substr(at_, n);
    at_ += n;
    return s;
  }
  bool done() const { return at_ == in_.size(); }

 private:
  const std::string& in_;
  std::size_t at_ = 0;
};

}  // namespace chute::core
