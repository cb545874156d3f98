// CRC-32C (Castagnoli), the checksum framing each event-log record.
//
// Reflected polynomial 0x82F63B78, initial value and final xor 0xFFFFFFFF, as in iSCSI,
// ext4 and SSE4.2's crc32 instruction; crc32c("123456789") == 0xE3069283.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace chute::storage {

// Continues a CRC: crc32c_extend(crc32c(a), b) == crc32c(a + b). Start from 0.
std::uint32_t crc32c_extend(std::uint32_t crc, const void* data, std::size_t size);

inline std::uint32_t crc32c(const void* data, std::size_t size) {
  return crc32c_extend(0, data, size);
}
inline std::uint32_t crc32c(std::string_view bytes) {
  return crc32c(bytes.data(), bytes.size());
}

}  // namespace chute::storage
