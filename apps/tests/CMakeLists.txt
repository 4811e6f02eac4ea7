# Command-line tests of the `stride` program: they run the built binary on the shipped
# scenarios and on the malformed fixtures in fixtures/, and check exit codes, stderr and the
# files written (cli_test.py, standard library only, run by Debian's /usr/bin/python3).
set(STRIDE_TEST_PYTHON /usr/bin/python3)
set(cli_test ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.py)
set(cli_work ${CMAKE_CURRENT_BINARY_DIR}/work)

# (a) the plain help must exit 0, even without Python (its text is checked by the "help" check).
add_test(NAME stride_cli.help_exit_code COMMAND stride_cli --help)

if(NOT EXISTS ${STRIDE_TEST_PYTHON})
  message(STATUS "apps/tests: ${STRIDE_TEST_PYTHON} not found, only the help test is registered")
  return()
endif()

foreach(check help simulate simulate_odeint errors missing report report_without_python)
  add_test(NAME stride_cli.${check}
           COMMAND ${STRIDE_TEST_PYTHON} ${cli_test} --stride $<TARGET_FILE:stride_cli>
                   --source ${PROJECT_SOURCE_DIR} --fixtures ${CMAKE_CURRENT_SOURCE_DIR}/fixtures
                   --work ${cli_work}/${check} ${check})
  set_tests_properties(stride_cli.${check} PROPERTIES TIMEOUT 600 LABELS cli)
endforeach()

# The analysis commands (orbit, floquet, basin, continue) on scenarios/rimless_wheel.toml,
# against the rimless wheel's closed form; `mpi` runs `mpirun -np 2 --allow-run-as-root
# --oversubscribe stride basin` and compares with the serial CSV (skipped, exit 77, without
# mpirun or without MPI support in this build).
set(analysis_cli_test ${CMAKE_CURRENT_SOURCE_DIR}/analysis_cli_test.py)
foreach(check help orbit floquet basin checkpoint progress mpi errors continue)
  add_test(NAME stride_cli.analysis_${check}
           COMMAND ${STRIDE_TEST_PYTHON} ${analysis_cli_test} --stride $<TARGET_FILE:stride_cli>
                   --source ${PROJECT_SOURCE_DIR} --work ${cli_work}/analysis_${check}
                   --mpi ${STRIDE_CLI_HAS_MPI} ${check})
  set_tests_properties(stride_cli.analysis_${check} PROPERTIES TIMEOUT 300 LABELS cli SKIP_RETURN_CODE 77)
endforeach()

# The independent scipy peer of the RABBIT time-scaling closed loop (scripts/rabbit_peer.py, used
# by bench/run_farrell_peer.sh): its own self-test (energy, eq. (4), impact, finite-time law).
add_test(NAME rabbit_peer COMMAND ${STRIDE_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/rabbit_peer_test.py)
set_tests_properties(rabbit_peer PROPERTIES TIMEOUT 300 LABELS python SKIP_RETURN_CODE 77)

# `stride bauer-structure` (structure_cli_test.py): a short search killed with SIGKILL and
# resumed equals the uninterrupted one; 2 threads and 2 MPI ranks give the same result (mpi:
# exit 77 = skipped without mpirun or MPI support); bad arguments.
set(structure_cli_test ${CMAKE_CURRENT_SOURCE_DIR}/structure_cli_test.py)
foreach(check kill mpi errors)
  add_test(NAME stride_cli.structure_${check}
           COMMAND ${STRIDE_TEST_PYTHON} ${structure_cli_test} --stride $<TARGET_FILE:stride_cli>
                   --work ${cli_work}/structure_${check} --mpi ${STRIDE_CLI_HAS_MPI} ${check})
  set_tests_properties(stride_cli.structure_${check} PROPERTIES TIMEOUT 600 LABELS cli SKIP_RETURN_CODE 77)
endforeach()
