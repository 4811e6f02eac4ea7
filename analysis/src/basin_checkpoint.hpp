#pragma once
/// \file basin_checkpoint.hpp
/// Internal: the checkpoint file of a basin run and the hash that identifies the run.

#include <cstdint>
#include <filesystem>
#include <mutex>
#include <string>
#include <vector>

#include "stride/analysis/basin.hpp"
#include "stride/analysis/checksum.hpp"

namespace stride::analysis::detail {

using analysis::fnv1a;

/// The canonical text of everything that determines the outcomes of a basin run (options that
/// change samples or their classification, the orbit, the map's settings, the user's tag);
/// doubles in hexadecimal (%a) so that the text and its hash are exact.
std::string run_identity(const BasinOptions& options, const hybrid::Vector& orbit_state,
                         const PoincareMap& map);

/// A checkpoint file:
///   stride-basin-checkpoint 1 hash=<16 hex digits> samples=<total>\n
///   <index> <class> <steps> <distance as %a>\n     (one line per finished sample)
/// Lines are appended with one write(2) each on an O_APPEND descriptor, so a SIGKILL leaves at
/// most one incomplete last line, which `open` drops (truncating the file to the last complete
/// line) before appending again.
class Checkpoint {
 public:
  /// Opens (creating it if needed) the checkpoint at `path` for a run with `hash` and `total`
  /// samples, and reads the finished samples into `done` / `outcomes` (sized `total`).
  /// \throws std::runtime_error if the file belongs to another run (hash or sample count),
  ///   is not a checkpoint, has a corrupt complete line, or cannot be read or written.
  Checkpoint(const std::filesystem::path& path, std::uint64_t hash, long total, std::vector<char>& done,
             std::vector<BasinSample>& outcomes);
  ~Checkpoint();
  Checkpoint(const Checkpoint&) = delete;
  Checkpoint& operator=(const Checkpoint&) = delete;

  /// Appends the outcome of sample `index` (thread-safe). \throws std::runtime_error on I/O errors.
  void append(long index, const BasinSample& sample);

  /// The header line for `hash` and `total` (with its newline).
  static std::string header(std::uint64_t hash, long total);
  /// One sample line (with its newline).
  static std::string line(long index, const BasinSample& sample);

 private:
  std::filesystem::path path_;
  int fd_ = -1;
  std::mutex mutex_;
};

}  // namespace stride::analysis::detail
