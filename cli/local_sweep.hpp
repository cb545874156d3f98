// The options of a sweep or campaign whose points run as child processes of this one
// (`chute sweep` and `chute campaign run` without --slurm): this executable, `jobs` points
// at once, and unless told (threads > 0) each point's share of the cores.
#pragma once

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <thread>

#include "provenance/batch/sweep.hpp"

namespace chute::cli {

inline provenance::SweepOptions local_sweep_options(std::size_t jobs, int threads) {
  provenance::SweepOptions options;
  options.executable = std::filesystem::read_symlink("/proc/self/exe");
  options.jobs = jobs;
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  options.threads =
      threads > 0 ? threads
                  : static_cast<int>(std::max<std::size_t>(1, cores / std::max<std::size_t>(1, jobs)));
  options.notice = [](const std::string& s) { std::fprintf(stderr, "%s\n", s.c_str()); };
  return options;
}

}  // namespace chute::cli
