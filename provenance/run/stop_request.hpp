// Stopping a run on request: SIGTERM (a scheduler's time limit, a shutdown) and SIGINT
// (Ctrl-C) ask the run driver to finish its current chunk of steps, write a checkpoint,
// record `stopped` and return, so `chute resume` continues bit-exactly. A handler may only
// touch a lock-free atomic, so it records the signal and nothing else; the run driver polls
// stop_signal() between chunks of steps (run_driver.cpp).
#pragma once

#include <string>

namespace chute::provenance {

// Installs the SIGTERM and SIGINT handlers (for the verbs that drive a run). Repeated
// SIGTERMs are absorbed, since Slurm may send one again while the checkpoint is written;
// a second SIGINT kills at once, as a user pressing Ctrl-C twice expects.
void install_stop_handlers();

// Ignores SIGXFSZ for the whole process: a write past `ulimit -f` then fails with EFBIG and
// is reported like a full disk (file, reason, a `failed` record) instead of killing the
// process silently.
void ignore_file_size_signal();

// The signal that asked for a stop, or 0.
int stop_signal();

// Thrown where a stop cannot wait for a checkpoint (while settling, which has none).
struct StopRequested {};

// "SIGTERM", "SIGINT", or "signal N".
std::string signal_name(int signal_number);

}  // namespace chute::provenance
