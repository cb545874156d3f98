// The options of the verbs that step a simulation here (run, fork, resume, replay,
// reproduce, export-lammps): OpenMP threads and a budget of flowing steps, registered and
// applied in one place.
#pragma once

#include <omp.h>
#include <CLI/CLI.hpp>

#include <cstdint>

#include "cli/option_checks.hpp"
#include "provenance/run/run_driver.hpp"

namespace chute::cli {

// --threads N (0, the default: OpenMP's own choice).
inline void add_threads_option(CLI::App* cmd, int& threads) {
  cmd->add_option("--threads", threads, "OpenMP threads (results do not depend on it)")
      ->check(thread_count());
}

// --steps N (-1, the default: the whole duration).
inline void add_steps_option(CLI::App* cmd, long long& steps) {
  cmd->add_option("--steps", steps,
                  "Stop after this many flowing steps (resumable; default: the whole duration)")
      ->check(whole_number_at_least(0));
}

// Sets the process's thread count; call before anything runs in parallel.
inline void apply_threads(int threads) {
  if (threads > 0) omp_set_num_threads(threads);
}

// The step budget, into the driver's options.
inline void apply_steps(long long steps, provenance::DriverOptions& d) {
  if (steps >= 0) d.max_flow_steps = static_cast<std::uint64_t>(steps);
}

}  // namespace chute::cli
