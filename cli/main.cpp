// chute: the command-line front end. Each verb lives in its own verb_<name>.cpp and
// registers itself here; the logic they call lives in the libraries, where tests reach it.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "cli/verbs.hpp"
#include "provenance/stop_request.hpp"

int main(int argc, char** argv) {
  CLI::App app{"chute: reproducible DEM simulations of bidisperse chute flows"};
  app.require_subcommand(1);
  app.set_help_all_flag("--help-all", "Show help for every verb");
  chute::provenance::ignore_file_size_signal();
  chute::cli::register_verbs(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "chute: error: %s\n", e.what());
    return 1;
  }
  return chute::cli::exit_code();
}
