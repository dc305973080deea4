include(GoogleTest)

add_library(breakout_test_main OBJECT main.cpp)
target_link_libraries(breakout_test_main PUBLIC breakout_core GTest::gtest)

# One GoogleTest executable per suite; each test runs as its own ctest entry.
function(breakout_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE breakout_test_main breakout_core GTest::gtest)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;BREAKOUT_EXE=$<TARGET_FILE:breakout>;BREAKOUT_SOURCE=${CMAKE_SOURCE_DIR}")
endfunction()

breakout_test(test_darcy_thiem)
breakout_test(test_darcy_mms)
breakout_test(test_darcy_hard)
breakout_test(test_mesh)
target_compile_definitions(test_mesh PRIVATE BREAKOUT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
breakout_test(test_permeability)
target_compile_definitions(test_permeability PRIVATE BREAKOUT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
