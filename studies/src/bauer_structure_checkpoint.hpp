#pragma once
/// \file bauer_structure_checkpoint.hpp
/// Internal: the checkpoint of a structure search, an append-only text file
///
///   stride-structure-checkpoint 1 hash=<16 hex digits>\n
///   <line checksum, 16 hex> <case id> <method> <record as %a numbers, space separated>\n
///
/// one line per outer evaluation, appended with one write(2) on an O_APPEND descriptor and
/// fsync'ed, so a SIGKILL leaves at most one incomplete last line (no newline), which opening
/// drops. The header hash covers everything that determines an evaluation's values (resolution,
/// speeds, inner tolerances, outer mesh rules); each line carries the FNV-1a hash of the rest of
/// the line, so an edited or corrupted line is refused with its line number, not used.

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "stride/analysis/checksum.hpp"

namespace stride::studies::detail {

using analysis::hex_double;

class StructureCheckpoint {
 public:
  /// Opens or creates the file for a search with identity hash `hash` and reads its records.
  /// `writer` false: read only (the MPI ranks other than 0).
  /// \throws std::runtime_error for a file of another search, a corrupt line, or I/O errors.
  StructureCheckpoint(const std::filesystem::path& path, std::uint64_t hash, bool writer);
  ~StructureCheckpoint();
  StructureCheckpoint(const StructureCheckpoint&) = delete;
  StructureCheckpoint& operator=(const StructureCheckpoint&) = delete;

  /// The record stored under `key` ("<case> <method> <x as hex>"), or null.
  [[nodiscard]] const std::vector<double>* find(const std::string& key) const;
  /// Stores and appends a record (no-op on disk for a reader).
  void append(const std::string& key, const std::vector<double>& record);
  [[nodiscard]] std::size_t size() const { return records_.size(); }

 private:
  std::filesystem::path path_;
  int fd_ = -1;
  std::map<std::string, std::vector<double>> records_;
};

}  // namespace stride::studies::detail
