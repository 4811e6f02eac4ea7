#include "python_script.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <iostream>

extern char** environ;

namespace stride::cli {

std::filesystem::path python_interpreter() {
  if (const char* env = std::getenv("STRIDE_PYTHON"); env && *env) return env;
  return "/usr/bin/python3";
}

std::string run_python_script(const std::filesystem::path& python, const std::filesystem::path& script,
                              const std::vector<std::string>& script_args) {
  if (::access(python.c_str(), X_OK) != 0) return "Python interpreter " + python.string() + " not found";
  if (!std::filesystem::is_regular_file(script)) return "figure script " + script.string() + " not found";
  std::vector<std::string> all{python.string(), script.string()};
  all.insert(all.end(), script_args.begin(), script_args.end());
  std::vector<char*> argv;
  for (std::string& s : all) argv.push_back(s.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, STDERR_FILENO, STDOUT_FILENO);
  pid_t pid = 0;
  std::cout.flush();
  std::cerr.flush();
  const int rc = posix_spawn(&pid, python.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) return "cannot start " + python.string() + ": " + std::strerror(rc);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return std::string("waiting for the figure script failed: ") + std::strerror(errno);
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return "";
  if (WIFEXITED(status) && WEXITSTATUS(status) == 3)
    return "numpy/matplotlib are not available to " + python.string();
  if (WIFEXITED(status))
    return script.filename().string() + " failed with exit code " + std::to_string(WEXITSTATUS(status));
  return script.filename().string() + " was killed by a signal";
}

}  // namespace stride::cli
