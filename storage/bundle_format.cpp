#include "storage/bundle_format.hpp"

#include <fcntl.h>
#include <sys/stat.h>

#include <array>
#include <cstring>
#include <vector>

#include "storage/crc32c.hpp"
#include "storage/errors.hpp"
#include "storage/posix_io.hpp"

namespace chute::storage {
namespace {

constexpr std::string_view kMagic = "CHUTEBUNDLE\n";
constexpr std::uint32_t kVersion = 1;
constexpr std::uint32_t kEndMarker = 0xffffffffu;
constexpr std::size_t kHashBytes = 32;
// Names are paths inside a run; anything longer is damage, not a name.
constexpr std::uint32_t kMaxName = 4096;

template <class T>
void put_le(std::string& out, T v) {
  for (std::size_t i = 0; i < sizeof(T); ++i) out += static_cast<char>((v >> (8 * i)) & 0xff);
}

template <class T>
T get_le(const unsigned char* p) {
  T v = 0;
  for (std::size_t i = 0; i < sizeof(T); ++i) v |= static_cast<T>(p[i]) << (8 * i);
  return v;
}

std::uint32_t entry_crc(std::string_view name, std::string_view content) {
  return crc32c_extend(crc32c(name), content.data(), content.size());
}

std::string hex_to_bytes(const std::string& hex) {
  std::string out;
  for (std::size_t i = 0; i + 1 < hex.size(); i += 2)
    out += static_cast<char>(std::stoi(hex.substr(i, 2), nullptr, 16));
  return out;
}

// Sequential reads of an open bundle with a position for messages.
class Reader {
 public:
  explicit Reader(const fs::path& file) : file_(file), fd_(open_or_throw(file, O_RDONLY)) {
    struct stat st {};
    if (::fstat(fd_.get(), &st) != 0) throw_errno("cannot stat", file);
    size_ = static_cast<std::uint64_t>(st.st_size);
  }
  std::uint64_t size() const { return size_; }
  std::uint64_t offset() const { return offset_; }
  // Exactly n bytes or CorruptDataError (the file ends early).
  std::string take(std::uint64_t n, const std::string& what) {
    if (n > size_ - offset_)
      fail("truncated: " + what + " needs " + std::to_string(n) + " bytes, " +
           std::to_string(size_ - offset_) + " left");
    std::string out(n, '\0');
    if (read_up_to(fd_.get(), out.data(), n, file_) != n) fail("short read of " + what);
    offset_ += n;
    return out;
  }
  [[noreturn]] void fail(const std::string& why) const {
    throw CorruptDataError("bundle " + file_.string() + ": " + why + " (at byte " +
                           std::to_string(offset_) + ")");
  }
  void rewind() {
    if (::lseek(fd_.get(), 0, SEEK_SET) != 0) throw_errno("cannot seek", file_);
    offset_ = 0;
  }
  int fd() const { return fd_.get(); }

 private:
  fs::path file_;
  UniqueFd fd_;
  std::uint64_t size_ = 0;
  std::uint64_t offset_ = 0;
};

// Hashes the file's bytes before its final 32 and compares them with those.
void check_final_hash(Reader& in, const fs::path& file) {
  if (in.size() < kMagic.size() + 4 + 4 + kHashBytes) in.fail("too short to be a bundle");
  core::Sha256 hash;
  constexpr std::uint64_t kChunk = std::uint64_t{1} << 20;
  std::uint64_t left = in.size() - kHashBytes;
  while (left > 0) {
    const std::size_t n = static_cast<std::size_t>(std::min<std::uint64_t>(left, kChunk));
    hash.update(in.take(n, "content").data(), n);
    left -= n;
  }
  const std::string stored = in.take(kHashBytes, "the final SHA-256");
  if (hex_to_bytes(hash.finish_hex()) != stored)
    throw CorruptDataError("bundle " + file.string() +
                           ": the SHA-256 of its content does not match the one at its end: "
                           "the file was changed or damaged");
  in.rewind();
}

}  // namespace

bool is_valid_bundle_name(std::string_view name) {
  if (name.empty() || name.size() > kMaxName || name.front() == '/') return false;
  std::size_t start = 0;
  while (start <= name.size()) {
    const auto slash = name.find('/', start);
    const auto part =
        name.substr(start, slash == std::string_view::npos ? name.npos : slash - start);
    if (part.empty() || part.front() == '.') return false;
    for (char c : part)
      if (static_cast<unsigned char>(c) < 0x20 || c == '\\') return false;
    if (slash == std::string_view::npos) break;
    start = slash + 1;
  }
  return true;
}

BundleWriter::BundleWriter(const fs::path& destination)
    : destination_(destination),
      temp_(destination.parent_path().empty() ? fs::path(".") : destination.parent_path()) {
  std::string head(kMagic);
  put_le<std::uint32_t>(head, kVersion);
  write(head.data(), head.size());
}

void BundleWriter::write(const void* data, std::size_t size) {
  write_all(temp_.fd(), data, size, temp_.path());
  hash_.update(data, size);
}

void BundleWriter::add(std::string_view name, std::string_view content) {
  if (!is_valid_bundle_name(name))
    throw std::invalid_argument("not a bundle entry name: '" + std::string(name) + "'");
  std::string head;
  put_le<std::uint32_t>(head, static_cast<std::uint32_t>(name.size()));
  head += name;
  put_le<std::uint64_t>(head, content.size());
  put_le<std::uint32_t>(head, entry_crc(name, content));
  write(head.data(), head.size());
  write(content.data(), content.size());
}

void BundleWriter::commit() {
  std::string end;
  put_le<std::uint32_t>(end, kEndMarker);
  write(end.data(), end.size());
  const std::string digest = hex_to_bytes(hash_.finish_hex());
  write_all(temp_.fd(), digest.data(), digest.size(), temp_.path());
  temp_.commit(destination_, 0644);
}

void read_bundle(const fs::path& file,
                 const std::function<void(const std::string& name, std::string content)>& entry) {
  Reader in(file);
  if (in.size() >= kMagic.size() && in.take(kMagic.size(), "the magic") != kMagic)
    in.fail("not a chute bundle (no \"CHUTEBUNDLE\" header)");
  in.rewind();
  check_final_hash(in, file);

  // Structure pass first, so a bundle is refused before any entry has been handed on.
  auto walk = [&](bool deliver) {
    in.rewind();
    in.take(kMagic.size(), "the magic");
    const auto version = get_le<std::uint32_t>(
        reinterpret_cast<const unsigned char*>(in.take(4, "the version").data()));
    if (version != kVersion)
      in.fail("format version " + std::to_string(version) + ", this build reads version " +
              std::to_string(kVersion));
    while (true) {
      const std::string len = in.take(4, "an entry header");
      const auto name_size =
          get_le<std::uint32_t>(reinterpret_cast<const unsigned char*>(len.data()));
      if (name_size == kEndMarker) break;
      if (name_size == 0 || name_size > kMaxName) in.fail("bad entry name length");
      const std::string name = in.take(name_size, "an entry name");
      if (!is_valid_bundle_name(name)) in.fail("bad entry name");
      const std::string sizes = in.take(12, "the header of entry " + name);
      const auto* p = reinterpret_cast<const unsigned char*>(sizes.data());
      const auto size = get_le<std::uint64_t>(p);
      const auto crc = get_le<std::uint32_t>(p + 8);
      if (size > in.size() - in.offset()) in.fail("entry " + name + " runs past the end");
      std::string content = in.take(size, "entry " + name);
      if (entry_crc(name, content) != crc) in.fail("entry " + name + " fails its CRC32C");
      if (deliver) entry(name, std::move(content));
    }
    if (in.offset() + kHashBytes != in.size()) in.fail("unexpected bytes after the end record");
  };
  walk(false);
  walk(true);
}

}  // namespace chute::storage
