// The import path end to end: bundle -> store -> digest (issue 28). The input is a bundle
// whose CRCs and trailing SHA-256 need not be right: the harness reads its entries as
// they stand and seals them again with BundleWriter, so a mutation reaches the checks
// behind the hash (the log against the manifest, every object against every digest the
// log records for it, the checkpoints a run needs, paths inside the run's folder) instead
// of dying at the hash. Then:
//   - the import either refuses (an error of the storage or manifest kinds) and leaves the
//     store without a run, or succeeds;
//   - a run it imported verifies: its latest checkpoint restores with the recorded digest
//     and its profiles match their recorded hash (what `chute digest` and `resume` read).
// A violation aborts, which libFuzzer reports with the input.
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "fuzz_input.hpp"
#include "provenance/run/bundle.hpp"
#include "provenance/manifest/manifest.hpp"
#include "provenance/run/scratch_dir.hpp"
#include "storage/bundle_format.hpp"
#include "storage/checkpoint.hpp"
#include "storage/errors.hpp"
#include "storage/profiles_h5.hpp"
#include "storage/profiles_integrity.hpp"
#include "storage/run_store.hpp"

namespace {

using Entries = std::vector<std::pair<std::string, std::string>>;

template <class T>
bool take_le(std::string_view& in, T& v) {
  if (in.size() < sizeof(T)) return false;
  v = 0;
  for (std::size_t i = 0; i < sizeof(T); ++i)
    v |= static_cast<T>(static_cast<unsigned char>(in[i])) << (8 * i);
  in.remove_prefix(sizeof(T));
  return true;
}

// The entries of a bundle layout (magic, version, entries, end marker), CRCs and hash
// unread; false where the layout itself does not hold.
bool lenient_entries(std::string_view in, Entries& out) {
  constexpr std::string_view kMagic = "CHUTEBUNDLE\n";
  if (!in.starts_with(kMagic)) return false;
  in.remove_prefix(kMagic.size());
  std::uint32_t version = 0;
  if (!take_le(in, version)) return false;
  while (true) {
    std::uint32_t name_length = 0;
    if (!take_le(in, name_length)) return false;
    if (name_length == 0xffffffffu) return true;
    if (name_length > 4096 || in.size() < name_length) return false;
    std::string name(in.substr(0, name_length));
    in.remove_prefix(name_length);
    std::uint64_t length = 0;
    std::uint32_t crc = 0;
    if (!take_le(in, length) || !take_le(in, crc) || in.size() < length) return false;
    out.emplace_back(std::move(name), std::string(in.substr(0, length)));
    in.remove_prefix(length);
  }
}

[[noreturn]] void violated(const char* what) {
  std::fprintf(stderr, "fuzz_import: %s\n", what);
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace fs = std::filesystem;
  using namespace chute;
  Entries entries;
  if (!lenient_entries(std::string_view(reinterpret_cast<const char*>(data), size), entries))
    return 0;
  provenance::ScratchDir scratch("fuzz-import");
  const fs::path bundle = scratch.path() / "input.bundle";
  try {
    storage::BundleWriter w(bundle);
    for (const auto& [name, content] : entries) w.add(name, content);
    w.commit();
  } catch (const std::exception&) {
    return 0;  // a name BundleWriter refuses is never in a bundle chute wrote
  }
  storage::RunStore store(scratch.path() / "store");
  std::string id;
  try {
    id = provenance::import_bundle(store, bundle).run_id;
  } catch (const storage::StorageError&) {
  } catch (const provenance::ManifestError&) {
  } catch (const storage::ProfilesError&) {
  }
  if (id.empty()) {
    if (!store.list_runs().empty()) violated("a refused import left a run in the store");
    return 0;
  }
  // Imported: what digest and resume read must hold.
  const storage::RunStatus status = store.status(id);
  try {
    if (status.latest_checkpoint)
      storage::read_verified_checkpoint(store.objects(), status.latest_checkpoint->address,
                                        status.latest_checkpoint->digest);
    storage::verify_run_profiles(store.profiles_path(id), status);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz_import: %s\n", e.what());
    violated("an imported run does not verify");
  }
  if (status.finished && !status.latest_checkpoint) violated("a finished run with no checkpoint");
  return 0;
}
