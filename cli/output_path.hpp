// Outputs a user names with -o are never written inside a store: a bundle, figure or data
// file written over runs/<id>/events.log, profiles.h5 or an object would destroy the
// store's records (Chute writes there only through its own atomic, logged paths).
#pragma once

#include <filesystem>
#include <optional>
#include <string>

namespace chute::cli {

// Throws std::invalid_argument naming the option, the path and the store if `output`
// (after resolving symbolic links and "..") lies inside the store root `store_flag` names.
void refuse_output_inside_store(const std::string& output,
                                const std::optional<std::string>& store_flag,
                                const std::string& option = "-o");

}  // namespace chute::cli
