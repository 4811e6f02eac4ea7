#pragma once
/// \file mpi_session.hpp
/// MPI_Init / MPI_Finalize around one command, and the agreement on an exit code (only in a
/// build with STRIDE_WITH_MPI; included by the MPI parts of the commands).
#ifdef STRIDE_WITH_MPI
#include <mpi.h>

#include <iostream>
#include <string>

#include "error.hpp"

namespace stride::cli {

/// MPI_Init / MPI_Finalize around one command.
class MpiSession {
 public:
  MpiSession() {
    int initialized = 0;
    MPI_Initialized(&initialized);
    if (!initialized) {
      MPI_Init(nullptr, nullptr);
      owner_ = true;
    }
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
  }
  ~MpiSession() {
    if (owner_) MPI_Finalize();
  }
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  [[nodiscard]] int rank() const { return rank_; }
  [[nodiscard]] int size() const { return size_; }

  /// The largest `code` over the ranks; when it is not 0 the lowest rank holding it prints
  /// its one-line `error`, so that a failure is reported once.
  int agree(int code, const std::string& error) const {
    int worst = 0;
    MPI_Allreduce(&code, &worst, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
    if (worst == 0) return 0;
    int mine = code == worst ? rank_ : size_;
    int reporter = size_;
    MPI_Allreduce(&mine, &reporter, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
    if (reporter == rank_) std::cerr << "stride: error: " << one_line(error) << "\n" << std::flush;
    return worst;
  }

 private:
  bool owner_ = false;
  int rank_ = 0;
  int size_ = 1;
};

}  // namespace stride::cli
#endif
