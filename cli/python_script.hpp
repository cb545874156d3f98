// The figures are drawn by Python scripts (matplotlib + h5py) installed next to the chute
// binary; this runs one of them with Debian's /usr/bin/python3.
#pragma once

#include <string>
#include <vector>

namespace chute::cli {

// Runs `script` (a file name beside the chute binary) with `args` and waits for it.
// Returns its exit status (127 if python3 cannot start); throws std::runtime_error naming
// the path if the script is not installed. `verb` prefixes the messages ("chute plot").
int run_python_script(const std::string& verb, const std::string& script,
                      const std::vector<std::string>& args);

}  // namespace chute::cli
