#pragma once
/// \file structure_command.hpp
/// `stride bauer-structure`: Bauer2016's structure optimization (studies/bauer_structure.hpp)
/// from the command line, on threads or (under mpirun) across MPI ranks, with a checkpoint, and
/// its result file: the β per case with its provenance (command, commit, date), which the
/// "bauer2016_structure" study of `stride report` reads.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "stride/studies/bauer_structure.hpp"

namespace stride::cli {

/// The command's arguments (checked by command_line.cpp).
struct StructureArguments {
  std::filesystem::path out = "bauer_structure.json";  ///< --out FILE
  std::vector<std::string> cases;                      ///< --cases ID,... (empty: all)
  std::optional<int> degree, n_theta, max_evaluations, inner_evaluations, threads;
  std::optional<double> mesh_tolerance, initial_step;
  std::optional<std::vector<std::string>> nlopt_cases;  ///< --nlopt ID,... ("none": no comparison)
  std::optional<std::string> nlopt_method;              ///< --nlopt-method sbplx|bobyqa
  std::optional<std::filesystem::path> checkpoint;      ///< --checkpoint FILE
  std::string command_line;                             ///< the invocation, for the provenance
};

/// Runs the search and writes the result file (rank 0 under MPI). Returns the exit code.
/// \throws InputError for bad arguments.
int command_bauer_structure(const StructureArguments& args);

}  // namespace stride::cli
