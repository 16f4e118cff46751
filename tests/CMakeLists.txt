# Test tiers (CTest labels): unit (the C++ tests), mpi (the same on 2 ranks, and
# rank independence), smoke (the command-line tools, the case files, -help, the
# documents), verification, regression, reliability, expected-failure, faults,
# readers, and long (a period of the production case and its restart; not run
# by default).
#   ctest --test-dir build -L unit      # one tier
#   ctest --test-dir build -LE long     # the default command (scripts/run-tests.sh)
#   ctest --test-dir build -L long      # the long tier
set(RF_PYTHON /usr/bin/python3 CACHE FILEPATH "Python with numpy and h5py (Debian's)")
set(RF_MPIEXEC ${MPIEXEC_EXECUTABLE} CACHE FILEPATH "mpiexec used by the tests")
set(RF_TEST_ENV "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1;OMP_NUM_THREADS=1")
set(RF_APP $<TARGET_FILE:retinaflaps>)

function(rf_unit_test name)
  add_executable(${name} unit/${name}.cpp)
  target_link_libraries(${name} PRIVATE retinaflaps_lib)
  add_test(NAME unit.${name} COMMAND ${name})
  set_tests_properties(unit.${name} PROPERTIES LABELS unit ENVIRONMENT "${RF_TEST_ENV}")
endfunction()

# A unit test run again on 2 ranks: the same checks must hold in parallel.
function(rf_mpi_unit_test name)
  add_test(NAME mpi.${name} COMMAND ${RF_MPIEXEC} -n 2 $<TARGET_FILE:${name}>)
  set_tests_properties(mpi.${name} PROPERTIES LABELS mpi ENVIRONMENT "${RF_TEST_ENV}")
endfunction()

rf_unit_test(test_grid)
rf_unit_test(test_operators)
rf_unit_test(test_poisson)
rf_unit_test(test_row_fft)
rf_unit_test(test_fluid)
rf_unit_test(test_kernels)
rf_unit_test(test_transfer)
rf_unit_test(test_geometry)
rf_unit_test(test_filament)
rf_unit_test(test_constraint)
rf_mpi_unit_test(test_transfer)
rf_mpi_unit_test(test_fluid)
rf_mpi_unit_test(test_operators)
rf_mpi_unit_test(test_poisson)
rf_mpi_unit_test(test_constraint)

# Tests that run the application (Python drivers under tests/).
function(rf_app_test name label script)
  add_test(NAME ${label}.${name}
           COMMAND ${RF_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/${script} --app ${RF_APP} --mpiexec ${RF_MPIEXEC}
                   --workdir ${CMAKE_CURRENT_BINARY_DIR}/work/${name} ${ARGN}
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(${label}.${name} PROPERTIES LABELS ${label}
                       ENVIRONMENT "${RF_TEST_ENV};PYTHONPATH=${CMAKE_CURRENT_SOURCE_DIR}")
endfunction()

rf_app_test(taylor_green verification verification/taylor_green.py)
rf_app_test(rank_independence mpi mpi/rank_independence.py)
rf_app_test(bad_input expected-failure expected_failure/bad_input.py)
rf_app_test(help_lists_options smoke cli/help_lists_options.py)
rf_app_test(stokes_layer verification verification/stokes_layer.py)
rf_app_test(stokes_layer_boundary verification verification/stokes_layer_boundary.py)
rf_app_test(probes smoke cli/probes.py)
rf_app_test(filaments verification verification/filaments.py)
rf_app_test(coupled_time_order verification verification/coupled_time_order.py)
rf_app_test(retina_coarse regression regression/retina_coarse.py)
rf_app_test(flaps_rank_independence mpi mpi/flaps_rank_independence.py)
rf_app_test(retina_constraint regression regression/retina_constraint.py)
rf_app_test(constraint_rank_independence mpi mpi/constraint_rank_independence.py)
rf_app_test(restart reliability reliability/restart.py)
rf_app_test(step_retry reliability reliability/step_retry.py)
rf_app_test(fuzz_options expected-failure expected_failure/fuzz_options.py)
rf_app_test(jobs smoke cli/jobs.py)
rf_app_test(case_files smoke cli/case_files.py)
rf_app_test(case_names smoke cli/case_names.py)
rf_app_test(docs_files smoke cli/docs_files.py)
rf_app_test(postprocess_synthetic smoke cli/postprocess_synthetic.py)
rf_app_test(slip_stats smoke cli/slip_stats.py)
rf_app_test(production_period long long/production_period.py)

# ParaView's XDMF readers on fields.xmf (label readers): under pvpython
# (Debian's python3-paraview; scripts/setup-debian.sh --readers); skipped
# (exit 77) where it is not installed.
find_program(RF_PVPYTHON pvpython)
if(RF_PVPYTHON)
  set(RF_READER_PYTHON ${RF_PVPYTHON})
else()
  set(RF_READER_PYTHON ${RF_PYTHON})
endif()
add_test(NAME readers.xdmf_readers
         COMMAND ${RF_READER_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/readers/xdmf_readers.py --app ${RF_APP}
                 --mpiexec ${RF_MPIEXEC} --workdir ${CMAKE_CURRENT_BINARY_DIR}/work/xdmf_readers
         WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
set_tests_properties(readers.xdmf_readers PROPERTIES LABELS readers SKIP_RETURN_CODE 77 TIMEOUT 300
                     ENVIRONMENT "${RF_TEST_ENV};PYTHONPATH=${CMAKE_CURRENT_SOURCE_DIR}")

# The fault tier (tests/faults/): full disks, unwritable directories, damaged
# checkpoints, two writers, bad values, signals, on 2 ranks. Each test has a
# wall-clock limit (none can hang); one that cannot produce its fault (a tmpfs
# mount not allowed) is skipped (exit 77). ctest --test-dir build -L faults
function(rf_fault_test name script)
  rf_app_test(${name} faults faults/${script})
  set_tests_properties(faults.${name} PROPERTIES TIMEOUT 400 SKIP_RETURN_CODE 77)
endfunction()
rf_fault_test(filesystem filesystem.py)
rf_fault_test(checkpoints checkpoints.py)
rf_fault_test(two_writers two_writers.py)
rf_fault_test(bad_values bad_values.py)
rf_fault_test(signals signals.py)
