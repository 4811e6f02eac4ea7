#pragma once
/// \file error.hpp
/// The two kinds of failure of the `stride` program and their exit codes.

#include <stdexcept>
#include <string>
#include <string_view>

namespace stride::cli {

/// Exit code of a successful run (including runs that stop early with Zeno or an event limit).
inline constexpr int kExitOk = 0;
/// Exit code of a runtime failure: solver failure, non-finite state, unwritable output.
inline constexpr int kExitRuntime = 1;
/// Exit code of bad input: command line, scenario file, unknown model or parameter.
inline constexpr int kExitInput = 2;

/// Bad input from the user (command line or scenario file). The message is complete and
/// already names the file and line where known, e.g. "s.toml: line 3: unknown key 'x'".
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A failure while running or writing results (exit code 1).
class RuntimeFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// `text` with every line break (and other control character) replaced by a space, so that
/// each diagnostic is exactly one line on stderr.
inline std::string one_line(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    out.push_back((static_cast<unsigned char>(c) < 0x20 || c == 0x7f) ? ' ' : c);
  }
  while (!out.empty() && out.back() == ' ') out.pop_back();
  return out;
}

}  // namespace stride::cli
