// Connects the run driver's progress, notices and result to the terminal.
#pragma once

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "cli/progress.hpp"
#include "provenance/run/run_driver.hpp"
#include "provenance/run/stop_request.hpp"

namespace chute::cli {

inline provenance::DriverOptions terminal_driver_options() {
  provenance::DriverOptions o;
  auto bar = std::make_shared<std::unique_ptr<Progress>>();
  auto phase = std::make_shared<std::string>();
  // The moment of the previous message: a phase's first report comes after its first chunk
  // of steps, and the message before it ("pile: ...", "settled ...", "resuming ...") was
  // printed as the phase began, so its time is when the line's timing starts.
  auto last_event = std::make_shared<std::chrono::steady_clock::time_point>(
      std::chrono::steady_clock::now());
  o.progress = [bar, phase, last_event](const provenance::ProgressInfo& p) {
    if (!*bar || *phase != p.phase) {
      if (*bar) (*bar)->finish("");
      *phase = p.phase;
      *bar = std::make_unique<Progress>(p.phase, p.phase_end - p.phase_start, p.particles, 0,
                                        *last_event);
    }
    *last_event = std::chrono::steady_clock::now();
    char extra[64];
    std::snprintf(extra, sizeof extra, "KE %.4g", p.kinetic_energy);
    if (p.step >= p.phase_end) {
      (*bar)->finish(p.step - p.phase_start, extra);
      bar->reset();
    } else {
      (*bar)->update(p.step - p.phase_start, extra);
    }
  };
  o.notice = [bar, last_event](const std::string& text) {
    if (*bar) {
      (*bar)->finish("");
      bar->reset();
    }
    std::fprintf(stderr, "%s\n", text.c_str());
    *last_event = std::chrono::steady_clock::now();
  };
  return o;
}

// What run, resume and fork print when the driver returns; the last line is always the
// digest, which scripts and the tests read.
// A run stopped by a signal before its first checkpoint (while settling) has no digest yet.
inline void print_run_result(const storage::RunStore& store, const provenance::RunResult& r) {
  std::printf("run %s %s at step %llu%s\n", r.run_id.c_str(), r.finished ? "finished" : "stopped",
              static_cast<unsigned long long>(r.step),
              r.stop_signal ? (" by " + provenance::signal_name(r.stop_signal)).c_str() : "");
  std::error_code ec;
  if (r.finished && std::filesystem::is_regular_file(store.profiles_path(r.run_id), ec))
    std::printf("profiles %s\n", store.profiles_path(r.run_id).c_str());
  if (!r.digest.empty()) std::printf("digest %s\n", r.digest.c_str());
}

// 0, or for a run stopped by a signal 128 + its number, as a shell reports a process the
// signal ended: scripts (the Slurm job script) tell "stopped, resumable" from "failed" (1).
inline int run_exit_code(const provenance::RunResult& r) {
  return r.stop_signal != 0 ? 128 + r.stop_signal : 0;
}

}  // namespace chute::cli
