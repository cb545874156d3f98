// SHA-256 of a byte string, as lower-case hex (OpenSSL EVP).
#pragma once

#include <string>
#include <string_view>

namespace chute::provenance {

std::string sha256_hex(std::string_view bytes);

}  // namespace chute::provenance
