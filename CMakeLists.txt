cmake_minimum_required(VERSION 3.18)
project(breakout VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
add_compile_options(-Wall -Wextra)
# `#pragma omp simd` only (no OpenMP runtime, no threads): a loop with a sum may run in vector lanes.
# No contraction of a * b + c to a fused multiply-add: GCC contracts by default in C++ (also with
# -std=c++17), differently in a loop's scalar and vector forms and only where -march offers FMA,
# so without this the results changed with the build flags and with the compiler's vectorising.
add_compile_options(-fopenmp-simd -ffp-contract=off)
# The explicit FDEM's hot loops gain about 12 % from this CPU's vector units (bench/fdem_bench,
# 1e5 triangles: 2.34e7 -> 2.62e7 triangle-steps/s). Builds run where they are used; turn it off
# for a portable binary. Contraction to FMA is off (above), so results do not change with the flag.
option(BREAKOUT_NATIVE "Optimise for the build machine's CPU (-march=native)" ON)
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag(-march=native BREAKOUT_HAS_MARCH_NATIVE)
if(BREAKOUT_NATIVE AND BREAKOUT_HAS_MARCH_NATIVE)
  add_compile_options(-march=native)
endif()

# --- dependencies (all Debian packages, see scripts/setup.sh) -------------------------------
find_package(PkgConfig REQUIRED)
pkg_check_modules(PETSC REQUIRED IMPORTED_TARGET PETSc)
find_package(MPI REQUIRED COMPONENTS C CXX)          # PETSc.pc carries no MPI include path
set(HDF5_PREFER_PARALLEL ON)
find_package(HDF5 REQUIRED COMPONENTS C)             # PETSc.pc omits the HDF5 include path
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_path(GMSH_INCLUDE_DIR gmsh.h REQUIRED)
find_library(GMSH_LIBRARY gmsh REQUIRED)
find_package(GTest REQUIRED)

add_library(breakout_deps INTERFACE)
target_link_libraries(breakout_deps INTERFACE PkgConfig::PETSC MPI::MPI_CXX MPI::MPI_C
                      ${HDF5_C_LIBRARIES} Eigen3::Eigen ${GMSH_LIBRARY})
target_include_directories(breakout_deps SYSTEM INTERFACE ${HDF5_C_INCLUDE_DIRS} ${GMSH_INCLUDE_DIR})

# --- the library: scene, mesh, options, output, driver + one folder per physics --------------
add_library(breakout_core
  src/mesh.cpp
  src/scene.cpp
  src/output.cpp
  app/driver.cpp
  app/run_checks.cpp
  app/run_output.cpp
  src/util.cpp
  src/output_stage.cpp
  src/options_check.cpp
  src/linear_solver.cpp
  src/checkpoint.cpp
  physics/darcy/darcy.cpp
  physics/darcy/permeability.cpp
  physics/elasticity/static_fe.cpp
  physics/fdem/model.cpp
  physics/fdem/system.cpp
  physics/fdem/joint_laws.cpp
  physics/fdem/loads.cpp
  physics/fdem/rules.cpp
  physics/fdem/partition.cpp
  physics/coupling/flow_coupling.cpp
  app/mechanics_options.cpp
  app/static_fe_run.cpp
  app/fdem/central_difference.cpp
  app/fdem/procedures.cpp
  app/fdem/integrate.cpp
  app/fdem/monitor.cpp
  app/fdem/run.cpp
)
target_include_directories(breakout_core PUBLIC ${CMAKE_SOURCE_DIR}/include ${CMAKE_SOURCE_DIR})
target_compile_definitions(breakout_core PUBLIC BREAKOUT_VERSION="${PROJECT_VERSION}"
                           BREAKOUT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_link_libraries(breakout_core PUBLIC breakout_deps)
# GCC 12 reports a false maybe-uninitialized inside its own AVX-512 intrinsics, reached through
# Eigen's dynamic matrices (the zone growth's small least-squares solves).
set_source_files_properties(physics/fdem/system.cpp PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)

add_executable(breakout app/main.cpp)
target_link_libraries(breakout PRIVATE breakout_core)

# Benchmarks (never timed tests): `cmake --build build --target bench`.
add_executable(darcy_bench bench/darcy_bench.cpp)
target_link_libraries(darcy_bench PRIVATE breakout_core)
add_executable(fdem_bench bench/fdem_bench.cpp)
target_link_libraries(fdem_bench PRIVATE breakout_core)
add_executable(fdem_scaling bench/fdem_scaling.cpp)
target_link_libraries(fdem_scaling PRIVATE breakout_core)
add_executable(contact_bench bench/contact_bench.cpp)
target_include_directories(contact_bench PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(contact_bench PRIVATE Eigen3::Eigen)
add_executable(darcy_baseline bench/darcy_baseline.cpp)
target_link_libraries(darcy_baseline PRIVATE breakout_core)
add_custom_target(bench
  COMMAND ${CMAKE_SOURCE_DIR}/bench/run_darcy_bench.sh ${CMAKE_BINARY_DIR}
  COMMAND ${CMAKE_BINARY_DIR}/fdem_bench
  COMMAND ${CMAKE_BINARY_DIR}/contact_bench
  COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/bench/speed_error.py $<TARGET_FILE:breakout>
  DEPENDS darcy_bench darcy_baseline fdem_bench contact_bench breakout WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} USES_TERMINAL)

enable_testing()
add_subdirectory(tests)
