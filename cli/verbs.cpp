#include "cli/verbs.hpp"

namespace chute::cli {

namespace {
int g_exit_code = 0;
}

void set_exit_code(int code) { g_exit_code = code; }
int exit_code() { return g_exit_code; }

void register_verbs(CLI::App& app) { register_run(app); }

}  // namespace chute::cli
