include(GoogleTest)

# One helper registers every test with a CTest label: unit, verification, study.
function(wingrock_test name label)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE wingrock::studies GTest::gtest_main wingrock_settings)
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES LABELS ${label})
endfunction()

wingrock_test(test_numerics unit test_gas.cpp test_block_tridiagonal.cpp test_grid.cpp test_theory.cpp
  test_models.cpp)
wingrock_test(test_study unit test_study.cpp)
wingrock_test(test_fitting unit test_fitting.cpp test_reduced_ode.cpp test_output_error.cpp)
wingrock_test(test_dynamics unit test_dynamics.cpp test_limit_cycle.cpp)
wingrock_test(test_freestream verification test_freestream.cpp)
wingrock_test(test_flaps verification test_flaps.cpp)
wingrock_test(test_cone verification test_cone.cpp)
wingrock_test(test_delta_theory verification test_delta_theory.cpp)
wingrock_test(test_far_field verification test_far_field.cpp)
wingrock_test(test_time_accuracy verification test_time_accuracy.cpp)
wingrock_test(study_conical_steady study study_conical_steady.cpp)
set_tests_properties(test_cone test_delta_theory test_far_field test_time_accuracy PROPERTIES LABELS "verification;slow")
set_tests_properties(study_conical_steady PROPERTIES TIMEOUT 3600)

add_test(NAME cli_bad_input
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_bad_input.sh $<TARGET_FILE:wingrock> ${CMAKE_CURRENT_BINARY_DIR}/cli_bad_input)
set_tests_properties(cli_bad_input PROPERTIES LABELS unit)
add_test(NAME cli_cone_run
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_cone_run.sh $<TARGET_FILE:wingrock> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/cli_cone_run)
set_tests_properties(cli_cone_run PROPERTIES LABELS verification)
add_test(NAME cli_free_roll_cone
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_free_roll_cone.sh $<TARGET_FILE:wingrock> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/cli_free_roll_cone)
set_tests_properties(cli_free_roll_cone PROPERTIES LABELS verification)
add_test(NAME cli_restart
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_restart.sh $<TARGET_FILE:wingrock> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/cli_restart)
set_tests_properties(cli_restart PROPERTIES LABELS verification)
add_test(NAME study_coupling
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/study_coupling.sh $<TARGET_FILE:wingrock> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/study_coupling)
set_tests_properties(study_coupling PROPERTIES LABELS study TIMEOUT 3600)
add_test(NAME cli_fit_phase
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_fit_phase.sh $<TARGET_FILE:wingrock> ${CMAKE_CURRENT_BINARY_DIR}/cli_fit_phase)
set_tests_properties(cli_fit_phase PROPERTIES LABELS verification)
add_test(NAME cli_flaps
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_flaps.sh $<TARGET_FILE:wingrock> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/cli_flaps)
set_tests_properties(cli_flaps PROPERTIES LABELS verification)
