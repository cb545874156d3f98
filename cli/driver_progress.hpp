// Connects the run driver's progress, notices and result to the terminal.
#pragma once

#include <cstdio>
#include <filesystem>
#include <memory>

#include "cli/progress.hpp"
#include "provenance/run_driver.hpp"

namespace chute::cli {

inline provenance::DriverOptions terminal_driver_options() {
  provenance::DriverOptions o;
  auto bar = std::make_shared<std::unique_ptr<Progress>>();
  auto phase = std::make_shared<std::string>();
  o.progress = [bar, phase](const provenance::ProgressInfo& p) {
    if (!*bar || *phase != p.phase) {
      if (*bar) (*bar)->finish("");
      *phase = p.phase;
      *bar = std::make_unique<Progress>(p.phase, p.phase_end - p.phase_start, p.particles);
    }
    char extra[64];
    std::snprintf(extra, sizeof extra, "KE %.4g", p.kinetic_energy);
    if (p.step >= p.phase_end) {
      (*bar)->finish(extra);
      bar->reset();
    } else {
      (*bar)->update(p.step - p.phase_start, extra);
    }
  };
  o.notice = [bar](const std::string& text) {
    if (*bar) {
      (*bar)->finish("");
      bar->reset();
    }
    std::fprintf(stderr, "%s\n", text.c_str());
  };
  return o;
}

// What run, resume and fork print when the driver returns; the last line is always the
// digest, which scripts and the tests read.
inline void print_run_result(const storage::RunStore& store, const provenance::RunResult& r) {
  std::printf("run %s %s at step %llu\n", r.run_id.c_str(), r.finished ? "finished" : "stopped",
              static_cast<unsigned long long>(r.step));
  std::error_code ec;
  if (r.finished && std::filesystem::is_regular_file(store.profiles_path(r.run_id), ec))
    std::printf("profiles %s\n", store.profiles_path(r.run_id).c_str());
  std::printf("digest %s\n", r.digest.c_str());
}

}  // namespace chute::cli
