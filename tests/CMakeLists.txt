include(GoogleTest)
find_program(MPIEXEC_EXE NAMES mpiexec REQUIRED)

add_library(breakout_test_main OBJECT main.cpp)
target_link_libraries(breakout_test_main PUBLIC breakout_core GTest::gtest)

# One GoogleTest executable per suite; each test runs as its own ctest entry.
function(breakout_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE breakout_test_main breakout_core GTest::gtest)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;HWLOC_COMPONENTS=-gl")
endfunction()

breakout_test(test_darcy_thiem)
breakout_test(test_darcy_mms)
breakout_test(test_darcy_hard)
breakout_test(test_mesh)
target_compile_definitions(test_mesh PRIVATE BREAKOUT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
breakout_test(test_permeability)
target_compile_definitions(test_permeability PRIVATE BREAKOUT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# One rank against two: the test binary itself runs under mpiexec -n 2.
add_executable(test_mpi test_mpi.cpp)
target_link_libraries(test_mpi PRIVATE breakout_test_main breakout_core GTest::gtest)
target_include_directories(test_mpi PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
foreach(t DirectSolverGivesTheSerialSolution CgGamgGivesTheSerialSolutionToTolerance
          P1AssemblyOnTwoRanksMatchesPetscFeAssemblyOnOne)
  add_test(NAME TwoRanks.${t}
           COMMAND ${MPIEXEC_EXE} --allow-run-as-root --oversubscribe -n 2 $<TARGET_FILE:test_mpi> --gtest_filter=TwoRanks.${t})
  set_tests_properties(TwoRanks.${t} PROPERTIES PROCESSORS 2 TIMEOUT 300
                       ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;HWLOC_COMPONENTS=-gl")
endforeach()
# The partitioned FDEM against one rank: the same binary under mpiexec -n 2 and -n 3 (oversubscribed).
add_executable(test_fdem_mpi test_fdem_mpi.cpp)
target_link_libraries(test_fdem_mpi PRIVATE breakout_test_main breakout_core GTest::gtest)
target_include_directories(test_fdem_mpi PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
foreach(n 2 3)
  foreach(t EveryElementHasOneOwnerAndTheCostIsBalanced BondedContinuumEqualsOneRankBitForBit
            LoadedFractureZoneEqualsOneRankBitForBit LoadedFractureZoneWithContactEqualsOneRankBitForBit
            EjectedFragmentEqualsOneRankBitForBit EjectedFragmentRemovedInTheHoleEqualsOneRankBitForBit
            ThrownWallPieceWithContactEqualsOneRankBitForBit
            BlocksStrikingAcrossTheCutEqualOneRankBitForBit ABrokenContactHaloFailsTheStep
            LoadedFractureZoneDampedWhereBondedEqualsOneRankBitForBit AnInvertedElementStopsEveryRankTogether RefusesTheZonesGrowth)
    add_test(NAME Ranks${n}.PartitionedFdem.${t}
             COMMAND ${MPIEXEC_EXE} --allow-run-as-root --oversubscribe -n ${n} $<TARGET_FILE:test_fdem_mpi>
                     --gtest_filter=PartitionedFdem.${t})
    set_tests_properties(Ranks${n}.PartitionedFdem.${t} PROPERTIES PROCESSORS ${n} TIMEOUT 300
                         ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;HWLOC_COMPONENTS=-gl")
  endforeach()
endforeach()
breakout_test(test_cli)
target_compile_definitions(test_cli PRIVATE BREAKOUT_SOURCE_DIR="${CMAKE_SOURCE_DIR}" BREAKOUT_EXE_PATH="$<TARGET_FILE:breakout>"
                          MPIEXEC_PATH="${MPIEXEC_EXE}")
add_dependencies(test_cli breakout)
breakout_test(test_checkpoint)
target_compile_definitions(test_checkpoint PRIVATE BREAKOUT_SOURCE_DIR="${CMAKE_SOURCE_DIR}" BREAKOUT_EXE_PATH="$<TARGET_FILE:breakout>")
add_dependencies(test_checkpoint breakout)
breakout_test(test_cli_safety)
target_compile_definitions(test_cli_safety PRIVATE BREAKOUT_EXE_PATH="$<TARGET_FILE:breakout>")
add_dependencies(test_cli_safety breakout)
breakout_test(test_analytic)
breakout_test(test_fdem_cst)
# GCC 12 reports a false maybe-uninitialized inside its own AVX-512 intrinsics, reached through Eigen.
target_compile_options(test_fdem_cst PRIVATE -Wno-maybe-uninitialized)
breakout_test(test_elasticity_fe)
breakout_test(test_fdem)
breakout_test(test_contact)
breakout_test(test_joint_law)
breakout_test(test_fracture)
breakout_test(test_coupling)
breakout_test(test_zone_growth)
breakout_test(test_fragments)
breakout_test(test_fdem_rules)
breakout_test(test_procedures)

# Fuzzing the input readers (.msh, .geo, YAML case files, option values): a fixed-seed sample of
# 40 cases; fails on any crash, hang or half-written output (tests/fuzz/fuzz_inputs.py).
add_test(NAME Fuzz.InputReadersSeededSample
         COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/tests/fuzz/fuzz_inputs.py --seed 1 --cases 40 --budget 60
                 --exe $<TARGET_FILE:breakout> --source ${CMAKE_SOURCE_DIR})
set_tests_properties(Fuzz.InputReadersSeededSample PROPERTIES TIMEOUT 120
                     ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")

# The tutorial docs/tutorial-user-mesh.md: every ./build/breakout command of its ```sh blocks, as
# written, on a coarse copy of its mesh (element sizes x 3) and a temporary output folder; exit 0,
# summary.json, the Darcy pressure within the boundary values (tests/tutorial/run_tutorial.py).
add_test(NAME Tutorial.UserMeshCommandsRunAsWritten
         COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/tests/tutorial/run_tutorial.py --exe $<TARGET_FILE:breakout>
                 --source ${CMAKE_SOURCE_DIR})
set_tests_properties(Tutorial.UserMeshCommandsRunAsWritten PROPERTIES TIMEOUT 180
                     ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")

# The folders are the layers: no #include points up (helpers <- physics <- app; docs/design.md).
add_test(NAME Layers.IncludesPointDownOrSideways
         COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/tests/layers/check_layers.py ${CMAKE_SOURCE_DIR})
