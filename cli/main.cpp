// chute: the command-line front end. Each verb lives in its own verb_<name>.cpp and
// registers itself here; the logic they call lives in the libraries, where tests reach it.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <string>

#include "cli/error_text.hpp"
#include "cli/mpi_world.hpp"
#include "cli/verbs.hpp"
#include "core/contact_batch.hpp"
#include "experiments/sampling_sums.hpp"
#include "provenance/run/stop_request.hpp"

namespace {

int run_verb(int argc, char** argv);

}  // namespace

int main(int argc, char** argv) {
  // Every rank knows the observables' exact sums before it follows or leads an engine.
  chute::experiments::register_sampling_sums();
  // Under mpirun/srun only rank 0 runs the verb; the other ranks follow its engines.
  if (!chute::cli::start_world(&argc, &argv)) return chute::cli::follow();
  return chute::cli::finish_world(run_verb(argc, argv));
}

namespace {

int run_verb(int argc, char** argv) {
  CLI::App app{"chute: reproducible DEM simulations of bidisperse chute flows"};
  app.require_subcommand(1);
  app.set_help_all_flag("--help-all", "Show help for every verb");
  chute::provenance::ignore_file_size_signal();
  chute::cli::register_verbs(app);
  // CLI11 would report an unknown verb as "A subcommand is required".
  if (argc > 1 && argv[1][0] != '-') {
    std::string known;
    bool found = false;
    for (const auto* verb : app.get_subcommands([](CLI::App*) { return true; })) {
      found = found || verb->get_name() == argv[1];
      known += (known.empty() ? "" : ", ") + verb->get_name();
    }
    if (!found) {
      std::fprintf(stderr, "chute: error: unknown verb \"%s\" (known: %s; see chute --help)\n",
                   chute::cli::error_text(argv[1]).c_str(), known.c_str());
      return 2;
    }
  }
  // CHUTE_SIMD caps the engine's instruction set (core/contact_batch.hpp); a bad value is
  // refused here, before any verb touches a store.
  try {
    chute::core::simd_in_use();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "chute: error: %s\n", chute::cli::error_text(e.what()).c_str());
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (std::string(e.what()).size() <= chute::cli::kErrorTextMax) return app.exit(e);
    std::fprintf(stderr, "%s\n", chute::cli::error_text(e.what()).c_str());
    return e.get_exit_code();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "chute: error: %s\n", chute::cli::error_text(e.what()).c_str());
    return 1;
  }
  return chute::cli::exit_code();
}

}  // namespace
