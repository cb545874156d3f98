// A large, word-aligned, zero-initialised byte buffer for whole messages (checkpoints).
//
// Memory comes straight from mmap with transparent huge pages requested. The reason is
// first-touch cost: a 10^6-particle checkpoint is ~270 MB, which as 4 KiB pages means
// ~66 000 page faults on first write, and on the project's VMs those cost more than
// encoding the checkpoint itself. Fresh anonymous pages are zero, which is also what Cap'n
// Proto requires of a segment it builds into, so no memset pass is needed either.
#pragma once

#include <cstddef>
#include <string_view>

namespace chute::storage {

class ByteBuffer {
 public:
  ByteBuffer() = default;
  explicit ByteBuffer(std::size_t size);  // zero-filled
  ~ByteBuffer();
  ByteBuffer(ByteBuffer&& other) noexcept;
  ByteBuffer& operator=(ByteBuffer&& other) noexcept;
  ByteBuffer(const ByteBuffer&) = delete;
  ByteBuffer& operator=(const ByteBuffer&) = delete;

  char* data() { return data_; }
  const char* data() const { return data_; }
  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  std::string_view view() const { return {data_, size_}; }
  operator std::string_view() const { return view(); }

  // Changes the size, keeping the first min(old, new) bytes; bytes added are zero.
  void resize(std::size_t new_size);

 private:
  char* data_ = nullptr;  // 8-byte aligned (page aligned, in fact) when non-null
  std::size_t size_ = 0;
  std::size_t mapped_ = 0;  // bytes mapped at data_
};

}  // namespace chute::storage
