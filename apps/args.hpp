#pragma once
/// \file args.hpp
/// Command-line arguments of one `stride` command: positionals and `--name VALUE` options.

#include <initializer_list>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace stride::cli {

/// Parsed command-line arguments of one command.
struct Arguments {
  std::vector<std::string> positional;
  std::map<std::string, std::string> options;
  bool help = false;
};

/// Splits `args` into positionals and `--name VALUE` / `--name=VALUE` options out of
/// `allowed`. \throws InputError for unknown options or missing values.
Arguments parse_arguments(const std::vector<std::string>& args, std::string_view command,
                          std::initializer_list<std::string_view> allowed);

}  // namespace stride::cli
