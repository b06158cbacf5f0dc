include(GoogleTest)

# One helper registers every GoogleTest executable: each test case becomes a CTest
# test (`ctest -R Suite.Case` selects one), labelled unit, verification or study
# (verification-slow for the long verifications, which `-L verification` selects too
# and the asan preset leaves out), linked to the narrowest library it needs.
#   wingrock_test(NAME name LINK library LABELS labels [TIMEOUT s] SOURCES files...)
function(wingrock_test)
  cmake_parse_arguments(T "" "NAME;LINK;TIMEOUT" "LABELS;SOURCES" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LINK} GTest::gtest_main wingrock_settings)
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 1500)
  endif()
  # One label a test: CMake 3.25's gtest_discover_tests splits list-valued properties.
  gtest_discover_tests(${T_NAME} DISCOVERY_MODE PRE_TEST
    PROPERTIES LABELS ${T_LABELS} TIMEOUT ${T_TIMEOUT})
endfunction()

wingrock_test(NAME test_numerics LINK wingrock::core LABELS unit
  SOURCES test_gas.cpp test_upwind.cpp test_block_tridiagonal.cpp test_characteristics.cpp test_grid.cpp
  test_theory.cpp)
wingrock_test(NAME test_dynamics LINK wingrock::core LABELS unit SOURCES test_dynamics.cpp test_limit_cycle.cpp test_feedback.cpp)
wingrock_test(NAME test_history LINK wingrock::core LABELS unit SOURCES test_history.cpp)
wingrock_test(NAME test_simulation LINK wingrock::core LABELS verification SOURCES test_simulation.cpp)
wingrock_test(NAME test_study_fuzz LINK wingrock::studies LABELS unit SOURCES test_study_fuzz.cpp)
target_compile_definitions(test_study_fuzz PRIVATE WINGROCK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
wingrock_test(NAME test_fitting LINK wingrock::fitting LABELS unit
  SOURCES test_fitting.cpp test_reduced_ode.cpp test_output_error.cpp test_models.cpp test_hopf.cpp test_closed_loop.cpp
  test_lag_model.cpp test_lag_flap.cpp test_model_file.cpp)
wingrock_test(NAME test_tuner LINK wingrock::optim LABELS unit SOURCES test_tuner.cpp)
wingrock_test(NAME test_study LINK wingrock::studies LABELS unit SOURCES test_study.cpp)
wingrock_test(NAME test_allocation LINK wingrock::core LABELS unit SOURCES test_allocation.cpp)
wingrock_test(NAME test_parallel LINK wingrock::core LABELS unit SOURCES test_parallel.cpp)
wingrock_test(NAME test_freestream LINK wingrock::core LABELS verification SOURCES test_freestream.cpp)
wingrock_test(NAME test_three_d LINK wingrock::core LABELS verification SOURCES test_three_d.cpp)
wingrock_test(NAME test_sweep_precision LINK wingrock::core LABELS verification SOURCES test_sweep_precision.cpp)
wingrock_test(NAME test_flaps LINK wingrock::core LABELS verification SOURCES test_flaps.cpp)
wingrock_test(NAME test_stability LINK wingrock::core LABELS verification SOURCES test_stability.cpp)
wingrock_test(NAME test_harmonic_balance LINK wingrock::core LABELS verification SOURCES test_harmonic_balance.cpp)
wingrock_test(NAME test_chunked_nvector LINK "wingrock::core;SUNDIALS::nvecserial" LABELS unit
  SOURCES test_chunked_nvector.cpp)
foreach(t cone delta_theory far_field time_accuracy)
  wingrock_test(NAME test_${t} LINK wingrock::core LABELS verification-slow SOURCES test_${t}.cpp)
endforeach()
wingrock_test(NAME study_conical_steady LINK wingrock::core LABELS study TIMEOUT 3600 SOURCES study_conical_steady.cpp)

# A bash test script: name, label, script, then its arguments.
function(wingrock_script_test name label script)
  add_test(NAME ${name} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/${script} ${ARGN})
  set_tests_properties(${name} PROPERTIES LABELS ${label})
endfunction()

set(WR $<TARGET_FILE:wingrock>)
set(BIN ${CMAKE_CURRENT_BINARY_DIR})
wingrock_script_test(cli_bad_input unit cli_bad_input.sh ${WR} ${BIN}/cli_bad_input)
wingrock_script_test(cli_cone_run verification cli_cone_run.sh ${WR} ${PROJECT_SOURCE_DIR} ${BIN}/cli_cone_run)
wingrock_script_test(cli_free_roll_cone verification cli_free_roll_cone.sh ${WR} ${PROJECT_SOURCE_DIR} ${BIN}/cli_free_roll_cone)
wingrock_script_test(cli_restart verification cli_restart.sh ${WR} ${PROJECT_SOURCE_DIR} ${BIN}/cli_restart)
wingrock_script_test(cli_fit_phase verification cli_fit_phase.sh ${WR} ${BIN}/cli_fit_phase)
wingrock_script_test(cli_flaps verification cli_flaps.sh ${WR} ${PROJECT_SOURCE_DIR} ${BIN}/cli_flaps)
wingrock_script_test(cli_tune verification cli_tune.sh ${WR} ${PROJECT_SOURCE_DIR} ${BIN}/cli_tune)
wingrock_script_test(cli_provenance verification cli_provenance.sh ${WR} ${PROJECT_SOURCE_DIR} ${BIN}/cli_provenance)
wingrock_script_test(cli_harmonic_balance verification cli_harmonic_balance.sh ${WR} ${PROJECT_SOURCE_DIR} ${BIN}/cli_harmonic_balance)
wingrock_script_test(cli_sweep verification cli_sweep.sh ${WR} ${PROJECT_SOURCE_DIR} ${BIN}/cli_sweep)
# Sweeps and tuning studies on MPI ranks; skipped, with the reason, by a build without MPI.
if(WINGROCK_MPI)
  wingrock_script_test(mpi_studies verification mpi_studies.sh ${WR} ${PROJECT_SOURCE_DIR} ${BIN}/mpi_studies
    ${MPIEXEC_EXECUTABLE})
  set_tests_properties(mpi_studies PROPERTIES TIMEOUT 900)
else()
  add_test(NAME mpi_studies COMMAND sh -c "echo 'mpi_studies skipped: this build has no MPI ranks (install libopenmpi-dev and openmpi-bin, then ./wingrock reconfigures; or cmake -DWINGROCK_MPI=ON)'; exit 77")
  set_tests_properties(mpi_studies PROPERTIES SKIP_RETURN_CODE 77 LABELS verification)
endif()
wingrock_script_test(study_coupling study study_coupling.sh ${WR} ${PROJECT_SOURCE_DIR} ${BIN}/study_coupling)
set_tests_properties(study_coupling PROPERTIES TIMEOUT 3600)
wingrock_script_test(study_rock_free study study_rock_free.sh ${WR} ${PROJECT_SOURCE_DIR} ${BIN}/study_rock_free)
set_tests_properties(study_rock_free PROPERTIES TIMEOUT 3600)
wingrock_script_test(study_rock3d study study_rock3d.sh ${WR} ${PROJECT_SOURCE_DIR} ${BIN}/study_rock3d)
wingrock_script_test(study_lag_model study study_lag_model.sh ${WR} ${PROJECT_SOURCE_DIR} ${BIN}/study_lag_model)
set_tests_properties(study_lag_model PROPERTIES TIMEOUT 3600)
wingrock_script_test(study_alpha_c study study_alpha_c.sh ${WR} ${PROJECT_SOURCE_DIR} ${BIN}/study_alpha_c)
set_tests_properties(study_alpha_c PROPERTIES TIMEOUT 3600)
set_tests_properties(study_rock3d PROPERTIES TIMEOUT 3600)

# The installed package: install this build into a folder, then configure, build
# and run a small project that finds it with find_package(wingrock).
# (A sanitizer build's libraries need the sanitizer runtime in the consumer too.)
set(consumer_link_flags "")
if(WINGROCK_SANITIZE)
  set(consumer_link_flags "-fsanitize=address,undefined")
endif()
wingrock_script_test(install_consumer unit install_consumer.sh ${CMAKE_COMMAND} ${PROJECT_BINARY_DIR}
  ${CMAKE_CURRENT_SOURCE_DIR}/consumer ${BIN}/install_consumer ${PROJECT_SOURCE_DIR} "${consumer_link_flags}")
set_tests_properties(install_consumer PROPERTIES TIMEOUT 900)

# The Python module through pytest (Debian's python3 with python3-pytest and NumPy).
if(TARGET wingrock_python)
  add_test(NAME python_module COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
    ${CMAKE_CURRENT_SOURCE_DIR}/test_python.py)
  set_tests_properties(python_module PROPERTIES LABELS verification
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;WINGROCK_SOURCE=${PROJECT_SOURCE_DIR};WINGROCK_TEST_WORK=${BIN}/python_module;WINGROCK_BIN=$<TARGET_FILE:wingrock>")
endif()
