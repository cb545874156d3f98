#include "storage/byte_buffer.hpp"

#include <sys/mman.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <new>
#include <utility>

namespace chute::storage {
namespace {

constexpr std::size_t kHugePage = std::size_t{2} << 20;

std::size_t round_up(std::size_t n, std::size_t to) {
  return (n + to - 1) / to * to;
}

// Maps at least size bytes, huge-page aligned when large enough to benefit, so the kernel
// can back it with 2 MiB pages.
char* map(std::size_t size, std::size_t* mapped) {
  const bool huge = size >= kHugePage;
  const std::size_t length = round_up(size, huge ? kHugePage : 4096);
  const std::size_t slack = huge ? kHugePage : 0;  // room to align the start
  void* raw =
      ::mmap(nullptr, length + slack, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (raw == MAP_FAILED) throw std::bad_alloc();
  char* base = static_cast<char*>(raw);
  char* start = base;
  if (huge) {
    start = reinterpret_cast<char*>(round_up(reinterpret_cast<std::uintptr_t>(base), kHugePage));
    if (start > base) ::munmap(base, static_cast<std::size_t>(start - base));
    const std::size_t tail = static_cast<std::size_t>(base + length + slack - (start + length));
    if (tail > 0) ::munmap(start + length, tail);
    // Advice only: without THP support this is a no-op and 4 KiB pages are used.
    ::madvise(start, length, MADV_HUGEPAGE);
  }
  *mapped = length;
  return start;
}

}  // namespace

ByteBuffer::ByteBuffer(std::size_t size) : size_(size) {
  if (size > 0) data_ = map(size, &mapped_);
}

ByteBuffer::~ByteBuffer() {
  if (data_ != nullptr) ::munmap(data_, mapped_);
}

ByteBuffer::ByteBuffer(ByteBuffer&& other) noexcept
    : data_(std::exchange(other.data_, nullptr)),
      size_(std::exchange(other.size_, 0)),
      mapped_(std::exchange(other.mapped_, 0)) {}

ByteBuffer& ByteBuffer::operator=(ByteBuffer&& other) noexcept {
  if (this != &other) {
    if (data_ != nullptr) ::munmap(data_, mapped_);
    data_ = std::exchange(other.data_, nullptr);
    size_ = std::exchange(other.size_, 0);
    mapped_ = std::exchange(other.mapped_, 0);
  }
  return *this;
}

void ByteBuffer::resize(std::size_t new_size) {
  if (new_size <= mapped_) {
    // Shrinking or growing within the mapping: re-zero what a shrink left behind so bytes
    // added later read as zero, as documented.
    if (new_size > size_) std::memset(data_ + size_, 0, new_size - size_);
    size_ = new_size;
    return;
  }
  ByteBuffer bigger(std::max(new_size, 2 * mapped_));
  if (size_ > 0) std::memcpy(bigger.data_, data_, size_);
  bigger.size_ = new_size;
  *this = std::move(bigger);
}

}  // namespace chute::storage
