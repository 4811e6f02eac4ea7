#pragma once
/// \file python_script.hpp
/// Running the matplotlib figure scripts of scripts/ as child processes.

#include <filesystem>
#include <string>
#include <vector>

namespace stride::cli {

/// The interpreter for the figure scripts: $STRIDE_PYTHON, else /usr/bin/python3.
std::filesystem::path python_interpreter();

/// Runs `python script args...` with the child's stdout sent to our stderr. Returns "" on
/// success, else one line saying why not (missing interpreter or script, numpy/matplotlib
/// missing — the scripts exit with 3 then —, a failure exit code or a signal).
std::string run_python_script(const std::filesystem::path& python, const std::filesystem::path& script,
                              const std::vector<std::string>& args);

}  // namespace stride::cli
