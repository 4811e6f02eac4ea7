#include "mpi_basin.hpp"

#include <cstdlib>
#include <iostream>
#include <string>

#include "analysis_commands.hpp"
#include "error.hpp"

#ifdef STRIDE_WITH_MPI
#include <algorithm>
#include <stdexcept>

#include "mpi_session.hpp"
#endif

namespace stride::cli {

bool mpi_enabled() {
#ifdef STRIDE_WITH_MPI
  return true;
#else
  return false;
#endif
}

namespace {

/// World size and rank from the launcher's environment (before MPI_Init, or without MPI).
int env_int(const char* name, int fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::atoi(v) : fallback;
}

}  // namespace

bool secondary_rank() {
  return launched_by_mpirun() &&
         env_int("OMPI_COMM_WORLD_RANK", env_int("PMIX_RANK", env_int("PMI_RANK", 0))) != 0;
}

bool launched_by_mpirun() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"}) {
    if (const char* v = std::getenv(name); v && *v) return true;
  }
  return false;
}

#ifndef STRIDE_WITH_MPI

int command_basin_mpi(const BasinArguments& args) {
  const int size = env_int("OMPI_COMM_WORLD_SIZE", env_int("PMI_SIZE", 1));
  if (size <= 1) return command_basin_serial(args);
  // Every rank would compute everything and write the same files: refuse, on rank 0 only.
  if (env_int("OMPI_COMM_WORLD_RANK", env_int("PMI_RANK", 0)) == 0) {
    std::cerr << "stride: error: this stride was built without MPI support (CMake did not find OpenMPI): run "
                 "`stride basin` without mpirun, or with --threads N\n";
  }
  return kExitInput;
}

#else

int command_basin_mpi(const BasinArguments& args) {
  const MpiSession mpi;
  const int rank = mpi.rank();
  const int size = mpi.size();

  // 1. Arguments and scenario, on every rank (the same file: the same outcome everywhere).
  BasinJob job;
  int code = 0;
  std::string error;
  try {
    load_basin_job(args, job);
  } catch (const InputError& e) {
    code = kExitInput;
    error = e.what();
  } catch (const std::exception& e) {
    code = kExitRuntime;
    error = e.what();
  }
  if (const int c = mpi.agree(code, error)) return c;
  if (rank != 0) job.options.on_progress = nullptr;
  if (!job.options.checkpoint.empty()) job.options.checkpoint += ".rank" + std::to_string(rank);

  // 2. The orbit, on rank 0, broadcast bit for bit.
  analysis::PeriodicOrbit orbit;
  if (rank == 0) {
    try {
      orbit = find_job_orbit(job);
    } catch (const InputError& e) {
      code = kExitInput;
      error = e.what();
    } catch (const std::exception& e) {
      code = kExitRuntime;
      error = e.what();
    }
  }
  if (const int c = mpi.agree(code, error)) return c;
  const hybrid::HybridSystem& sys = *job.scenario.instance.system;
  const int n = sys.mode(sys.mode_index(job.scenario.analysis->section.mode)).dimension;
  hybrid::Vector state = rank == 0 ? orbit.state : hybrid::Vector::Zero(n);
  MPI_Bcast(state.data(), n, MPI_DOUBLE, 0, MPI_COMM_WORLD);

  // 3. This rank's samples: r, r + size, ...
  const long total = job.options.sample_count();
  std::vector<long> indices;
  for (long i = rank; i < total; i += size) indices.push_back(i);
  MPI_Barrier(MPI_COMM_WORLD);
  const double t0 = MPI_Wtime();
  std::vector<analysis::BasinSample> local;
  long resumed = 0;
  try {
    local = analysis::evaluate_basin_samples(job.factory, state, job.options, indices, &resumed);
  } catch (const std::invalid_argument& e) {
    code = kExitInput;
    error = job.scenario.path.string() + ": [basin]: " + e.what();
  } catch (const std::exception& e) {
    code = kExitRuntime;
    error = e.what();
  }
  if (const int c = mpi.agree(code, error)) return c;

  // 4. Gather (class, steps, distance) per sample to rank 0, in rank order.
  std::vector<double> send(3 * local.size());
  for (size_t j = 0; j < local.size(); ++j) {
    send[3 * j] = static_cast<double>(static_cast<int>(local[j].result));
    send[3 * j + 1] = static_cast<double>(local[j].steps);
    send[3 * j + 2] = local[j].distance;
  }
  std::vector<int> counts(static_cast<size_t>(size)), displs(static_cast<size_t>(size));
  long offset = 0;
  for (int q = 0; q < size; ++q) {
    const long share = q < total ? (total - q + size - 1) / size : 0;
    counts[static_cast<size_t>(q)] = static_cast<int>(3 * share);
    displs[static_cast<size_t>(q)] = static_cast<int>(offset);
    offset += 3 * share;
  }
  std::vector<double> recv(rank == 0 ? static_cast<size_t>(offset) : 0);
  MPI_Gatherv(send.data(), static_cast<int>(send.size()), MPI_DOUBLE, recv.data(), counts.data(),
              displs.data(), MPI_DOUBLE, 0, MPI_COMM_WORLD);
  long resumed_total = 0;
  MPI_Reduce(&resumed, &resumed_total, 1, MPI_LONG, MPI_SUM, 0, MPI_COMM_WORLD);
  const double wall = MPI_Wtime() - t0;
  if (rank != 0) return kExitOk;

  std::vector<analysis::BasinSample> all(static_cast<size_t>(total));
  for (int q = 0; q < size; ++q) {
    const double* p = recv.data() + displs[static_cast<size_t>(q)];
    for (long i = q, j = 0; i < total; i += size, ++j) {
      analysis::BasinSample& s = all[static_cast<size_t>(i)];
      s.result = static_cast<analysis::SampleClass>(static_cast<int>(p[3 * j]));
      s.steps = static_cast<int>(p[3 * j + 1]);
      s.distance = p[3 * j + 2];
    }
  }
  analysis::BasinResult result =
      analysis::summarize_basin(analysis::basin_orbit_chart(job.factory, state), job.options, std::move(all));
  result.resumed = resumed_total;
  result.computed = total - resumed_total;
  result.wall_seconds = wall;
  return finish_basin_job(job, orbit, result, size);
}

#endif

}  // namespace stride::cli
