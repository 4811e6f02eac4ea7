#pragma once
/// \file structure_result.hpp
/// The result file of `stride bauer-structure` (JSON): provenance (command, commit, date,
/// workers), the search options, and per case the optimum β of the pattern search and of the
/// NLopt comparison with their evaluation counts and histories. Written atomically (a temporary
/// file renamed into place); read back into a studies::StructureRecord for the report.

#include <filesystem>
#include <string>

#include "stride/studies/bauer_structure.hpp"
#include "stride/studies/bauer_structure_study.hpp"

namespace stride::cli {

struct StructureProvenance {
  std::string command, commit, date;
  int ranks = 1, threads = 0;
  double seconds = 0;
};

/// "ls_ls_lin" or "ls_ls_lin.dJ8" (a Table 3 row, optionally with d_J). \throws InputError.
studies::StructureCase parse_structure_case(const std::string& id);

/// \throws std::runtime_error when the file cannot be written.
void write_structure_result(const std::filesystem::path& path, const studies::StructureSearchOptions& options,
                            const studies::StructureSearchResult& result,
                            const StructureProvenance& provenance);

/// \throws InputError naming the file and the field for a missing or malformed file.
studies::StructureRecord read_structure_result(const std::filesystem::path& path);

}  // namespace stride::cli
