#pragma once
/// \file mpi_basin.hpp
/// `stride basin` under `mpirun`: the samples are spread over the ranks (rank r takes samples
/// r, r + size, r + 2·size, ...), each rank evaluates its share with
/// analysis::evaluate_basin_samples (threads and checkpoint as in a serial run; the checkpoint
/// of rank r is FILE.rank<r>), and rank 0 gathers the outcomes and writes the outputs. Every
/// outcome depends only on its sample, so the files equal a serial run's. The library knows
/// nothing of MPI; this file is compiled with it only when CMake finds OpenMPI
/// (STRIDE_WITH_MPI).

#include "args.hpp"

namespace stride::cli {

/// True when this program was built with MPI support.
bool mpi_enabled();

/// True when the environment says the process was started by mpirun (OpenMPI's
/// OMPI_COMM_WORLD_SIZE, or PMIx / PMI variables).
bool launched_by_mpirun();

/// True on the ranks other than 0 of an mpirun launch (from the launcher's environment, before
/// MPI_Init): they stay silent for --help and command-line errors, which every rank sees alike.
bool secondary_rank();

/// `stride basin` over MPI ranks (MPI_Init ... MPI_Finalize inside). Only rank 0 prints and
/// writes; errors are printed once, by rank 0 where possible. Returns the exit code.
/// \throws InputError when MPI support is not built in.
int command_basin_mpi(const BasinArguments& args);

}  // namespace stride::cli
