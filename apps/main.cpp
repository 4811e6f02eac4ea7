/// \file main.cpp
/// The `stride` program: the command line (command_line.hpp) with the mapping of failures onto
/// exit codes: 0 success, 1 runtime failure, 2 bad input, each failure one line on stderr (see
/// error.hpp). Under mpirun only rank 0 prints them (every rank sees the same command line).

#include <exception>
#include <iostream>
#include <new>
#include <string_view>

#include "command_line.hpp"
#include "error.hpp"
#include "mpi_basin.hpp"

namespace {

int fail(int code, std::string_view message) {
  if (!stride::cli::secondary_rank())
    std::cerr << "stride: error: " << stride::cli::one_line(message) << "\n";
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace stride::cli;
  try {
    return run_command_line(argc, argv);
  } catch (const InputError& e) {
    return fail(kExitInput, e.what());
  } catch (const RuntimeFailure& e) {
    return fail(kExitRuntime, e.what());
  } catch (const std::bad_alloc&) {
    return fail(kExitRuntime, "out of memory");
  } catch (const std::exception& e) {
    return fail(kExitRuntime, std::string("internal error: ") + e.what());
  }
}
