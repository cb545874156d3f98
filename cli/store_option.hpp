// The --store option every store verb takes, and opening the store it names.
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <string>

#include "storage/run_store.hpp"

namespace chute::cli {

inline void add_store_option(CLI::App* cmd, std::optional<std::string>& store) {
  cmd->add_option("--store", store, "Store directory (default: $CHUTE_STORE, else ./chute-store)");
}

inline storage::RunStore open_store(const std::optional<std::string>& flag) {
  return storage::RunStore(storage::resolve_store_root(flag));
}

}  // namespace chute::cli
