// The MPI communicator (built with CHUTE_WITH_MPI). Started only when the process was
// launched by mpirun/mpiexec or srun, so that a plain `chute` never initialises MPI and
// runs exactly as a build without it.
#pragma once

#include <memory>

#include "core/comm.hpp"

namespace chute::core {

// True if the environment names a rank set by an MPI launcher (Open MPI, PMIx, PMI).
bool launched_by_mpi();

// MPI_Init_thread (funneled: OpenMP threads never call MPI) and a communicator over
// MPI_COMM_WORLD whose errors are returned, not fatal, so a failing rank can be named.
std::shared_ptr<Comm> start_mpi(int* argc, char*** argv);

// MPI_Finalize, once every rank is done with the world communicator.
void finish_mpi();

}  // namespace chute::core
