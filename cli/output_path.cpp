#include "cli/output_path.hpp"

#include <stdexcept>

#include "storage/run_store.hpp"

namespace chute::cli {
namespace {

std::filesystem::path resolved(const std::filesystem::path& p) {
  std::error_code ec;
  std::filesystem::path r = std::filesystem::weakly_canonical(std::filesystem::absolute(p), ec);
  return ec ? std::filesystem::absolute(p).lexically_normal() : r;
}

bool inside(const std::filesystem::path& path, const std::filesystem::path& root) {
  auto p = path.begin();
  for (auto r = root.begin(); r != root.end(); ++r, ++p) {
    if (r->empty()) continue;  // a trailing separator
    if (p == path.end() || *p != *r) return false;
  }
  return true;
}

}  // namespace

void refuse_output_inside_store(const std::string& output,
                                const std::optional<std::string>& store_flag,
                                const std::string& option) {
  if (output.empty()) return;
  const std::filesystem::path root = resolved(storage::resolve_store_root(store_flag));
  const std::filesystem::path out = resolved(output);
  if (inside(out, root))
    throw std::invalid_argument(option + " " + output + " is inside the store " + root.string() +
                                " (as " + out.string() +
                                "); Chute writes into a store only through its own records: "
                                "choose a path outside it");
}

}  // namespace chute::cli
