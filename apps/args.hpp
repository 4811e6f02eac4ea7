#pragma once
/// \file args.hpp
/// The typed command-line arguments of the `stride` commands, filled in by the CLI11 parser of
/// command_line.cpp (which also checks them: one scenario file, non-empty values, --threads in
/// range) and read by the commands.

#include <filesystem>
#include <optional>
#include <string>

namespace stride::cli {

/// `stride simulate | orbit | floquet | continue SCENARIO.toml [--out DIR] [--backend NAME]`.
struct ScenarioArguments {
  std::filesystem::path scenario;         ///< the scenario file
  std::filesystem::path out_dir = "out";  ///< --out
  std::optional<std::string> backend;     ///< --backend, checked by parse_backend before loading
};

/// `stride basin`: ScenarioArguments plus --threads and --checkpoint.
struct BasinArguments : ScenarioArguments {
  std::optional<int> threads;                       ///< --threads, in [0, 1024] (0: all cores)
  std::optional<std::filesystem::path> checkpoint;  ///< --checkpoint FILE
};

}  // namespace stride::cli
