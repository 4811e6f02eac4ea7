#pragma once
/// \file command_line.hpp
/// The command line of the `stride` program, parsed by CLI11: every command with its positional
/// arguments and options (each declared once, with the doc its --help lists), the help texts,
/// and the translation of parse errors into one-line InputErrors.

namespace stride::cli {

/// Parses `argv` and runs the command it names. Returns the exit code (error.hpp): 0 after
/// --help or --version; 2 with the program's usage on stderr when no command is given.
/// \throws InputError for an unknown command or option, a missing or empty option value, an
///   option given twice, a missing or extra positional argument, or a bad --threads; and
///   whatever the command throws.
int run_command_line(int argc, const char* const* argv);

}  // namespace stride::cli
