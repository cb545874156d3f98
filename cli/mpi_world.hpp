// The ranks `chute` was started with. Under mpirun or srun (and a build with MPI), rank 0
// runs the verb as a single process would (it alone reads and writes the store and the
// log) while every other rank follows its engines (core::serve_simulations); a plain
// `chute` never starts MPI.
#pragma once

namespace chute::cli {

// Starts MPI if an MPI launcher started this process; returns true on the ranks that
// should go on to run the verb (rank 0, or the only process).
bool start_world(int* argc, char*** argv);

// On rank 0 after the verb: releases the followers, then ends MPI. Returns the exit code
// a follower should use when it is called there (0), or `code` on rank 0.
int finish_world(int code);

// Runs a follower rank to the end; its exit code.
int follow();

}  // namespace chute::cli
