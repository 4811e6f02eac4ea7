#pragma once
/// \file checkpoint_io.hpp
/// File handling shared by Stride's append-only checkpoints (basin runs, structure searches):
/// read the whole file if it exists, and append text with write(2) until all of it is written.
/// Errors are std::runtime_error("<label> <path>: <reason>").

#include <filesystem>
#include <string>
#include <string_view>

namespace stride::analysis {

/// The file's contents, or "" when it does not exist.
/// \throws std::runtime_error when it exists but is not a regular file or cannot be read.
std::string read_checkpoint_text(const std::filesystem::path& path, const std::string& label);

/// Writes all of `text` to the descriptor (retrying after EINTR and short writes).
/// \throws std::runtime_error with the errno text on failure.
void write_checkpoint_text(int fd, std::string_view text, const std::filesystem::path& path,
                           const std::string& label);

}  // namespace stride::analysis
