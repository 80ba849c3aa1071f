# SPDX-License-Identifier: MIT
cmake_minimum_required(VERSION 3.25)
project(perimeter VERSION 0.1.0 LANGUAGES CXX)

option(PERIMETER_BUILD_TESTS "Build the test suite" ON)
option(PERIMETER_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)
# Unity build of the module libraries: each library's sources compiled in
# batches of 8 (one parse of Eigen, yaml-cpp, nlohmann-json... per batch
# instead of per file). Measured on a whole Release build (g++ 12, 2 cores,
# 2026-12-21): 941 s of CPU without, ~640 s with. The per-file definitions
# of a batch share one translation unit, so two files of a library must not
# define the same internal name (anonymous namespace) with one signature.
# Test executables are built one file each either way (perimeter_add_test).
option(PERIMETER_UNITY_BUILD "Compile each module library in batches of sources (CMake unity build)" ON)
option(PERIMETER_BUILD_PYTHON "Build the Python bindings (skipped when pybind11 or Debian's python3 is missing)" ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
find_package(HWY 1.0 REQUIRED)  # Highway (libhwy-dev): the engine's vector kernel, dispatched at run time

# Warnings and floating-point rules, linked privately by every target.
# -ffp-contract=off: no FMA contraction, so that every code path (and every
# thread count) rounds the same way: determinism is bit-for-bit.
add_library(perimeter_options INTERFACE)
target_compile_features(perimeter_options INTERFACE cxx_std_20)
target_compile_options(perimeter_options INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
  -ffp-contract=off -fno-fast-math)
# The sanitizer build (scripts/test.sh builds it in build-asan): ASan and
# UBSan, with float-cast-overflow (a double outside an integer's range cast
# to it: not part of gcc's -fsanitize=undefined), every report fatal.
if(PERIMETER_SANITIZE)
  set(PERIMETER_SANITIZE_FLAGS -fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all)
  target_compile_options(perimeter_options INTERFACE ${PERIMETER_SANITIZE_FLAGS} -fno-omit-frame-pointer)
  target_link_options(perimeter_options INTERFACE ${PERIMETER_SANITIZE_FLAGS})
endif()

if(PERIMETER_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  # The unit tests' build cost (the CI's budget, scripts/test.sh): every
  # test source is compiled at -O1 (the code under test, in the module
  # libraries, keeps the build type's flags; with -ffp-contract=off and no
  # fast-math the optimisation level does not change one IEEE result), on
  # one precompiled header of GoogleTest, Eigen and the standard headers the
  # tests use. Measured on controller_test.cpp (g++ 12): 13.3 s of CPU at
  # -O3, 6.9 s at -O1 with the header.
  # The sanitizer build compiles the tests at -O0 (the module libraries stay
  # at its -O1): 12.3 s of CPU instead of 28.8 s for the same file.
  if(PERIMETER_SANITIZE)
    set(PERIMETER_TEST_COMPILE_OPTIONS -O0)
  else()
    set(PERIMETER_TEST_COMPILE_OPTIONS -O1)
  endif()
  add_library(perimeter_test_pch OBJECT cmake/test_pch.cpp)
  target_link_libraries(perimeter_test_pch PRIVATE GTest::gtest Eigen3::Eigen perimeter_options)
  target_compile_options(perimeter_test_pch PRIVATE ${PERIMETER_TEST_COMPILE_OPTIONS})
  target_precompile_headers(perimeter_test_pch PRIVATE
    <gtest/gtest.h> <Eigen/Core> <Eigen/Geometry>
    <algorithm> <cmath> <filesystem> <fstream> <random> <sstream> <string> <vector>)
endif()

# perimeter_add_test(name source... LIBS lib...)
function(perimeter_add_test name)
  if(NOT PERIMETER_BUILD_TESTS)
    return()
  endif()
  # LOCK NAME: the cases share a resource (a DDS domain): CTest runs them one at a time.
  cmake_parse_arguments(ARG "" "LOCK" "LIBS" ${ARGN})
  add_executable(${name} ${ARG_UNPARSED_ARGUMENTS})
  set_target_properties(${name} PROPERTIES UNITY_BUILD OFF)
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main perimeter_options)
  target_compile_options(${name} PRIVATE ${PERIMETER_TEST_COMPILE_OPTIONS})
  target_precompile_headers(${name} REUSE_FROM perimeter_test_pch)
  target_compile_definitions(${name} PRIVATE
    PERIMETER_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    PERIMETER_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
  # LABELS unit: the sanitizer build (scripts/test.sh) runs `ctest -L unit`.
  if(ARG_LOCK)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit RESOURCE_LOCK ${ARG_LOCK})
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
  endif()
  set_property(GLOBAL APPEND PROPERTY PERIMETER_UNIT_TESTS ${name})
endfunction()

# Module chain (docs/architecture.md): each module links only the ones below it.
set(CMAKE_UNITY_BUILD ${PERIMETER_UNITY_BUILD})
set(CMAKE_UNITY_BUILD_BATCH_SIZE 8)
add_subdirectory(src/perimeter/core)
add_subdirectory(src/perimeter/curve)
add_subdirectory(src/perimeter/control)
add_subdirectory(src/perimeter/dynamics)
add_subdirectory(src/perimeter/metrics)
add_subdirectory(src/perimeter/config)
add_subdirectory(src/perimeter/sensing)
add_subdirectory(src/perimeter/sim)
add_subdirectory(src/perimeter/io)
# The fleet runtime (docs/runtime.md) on Eclipse Cyclone DDS: built when
# CycloneDDS is found (Debian: cyclonedds-dev, cyclonedds-tools for idlc).
find_package(CycloneDDS QUIET)
option(PERIMETER_BUILD_RUNTIME "Build the DDS fleet runtime (perimeter agent/world/launch)" ${CycloneDDS_FOUND})
if(PERIMETER_BUILD_RUNTIME AND CycloneDDS_FOUND)
  add_subdirectory(src/perimeter/runtime)
elseif(PERIMETER_BUILD_RUNTIME)
  message(WARNING "CycloneDDS not found: the fleet runtime (perimeter agent/world/launch) is not built")
endif()
add_subdirectory(src/perimeter/view)
add_subdirectory(src/perimeter/report)
add_subdirectory(src/perimeter/analysis)
add_subdirectory(src/perimeter/campaign)
add_subdirectory(apps/perimeter)
if(PERIMETER_BUILD_PYTHON)
  add_subdirectory(python)
endif()
add_subdirectory(viewer ${PROJECT_BINARY_DIR}/viewer-cmake)  # build/viewer/ holds only the page
add_subdirectory(benchmarks)
# The installed CMake package: find_package(perimeter) (cmake/PerimeterInstall.cmake).
include(cmake/PerimeterInstall.cmake)
if(PERIMETER_BUILD_TESTS)
  add_subdirectory(tests)
  # What the sanitizer build of scripts/test.sh needs: every unit test, the
  # CLI and the fuzzer (not the runtime's DDS tests, Python or the viewer).
  get_property(PERIMETER_UNIT_TEST_TARGETS GLOBAL PROPERTY PERIMETER_UNIT_TESTS)
  add_custom_target(sanitizer_suite DEPENDS ${PERIMETER_UNIT_TEST_TARGETS} perimeter perimeter_fuzz)
endif()
