# SPDX-License-Identifier: MIT
# The C++ examples, built against an installed perimeter:
#
#   cmake --install build --prefix /opt/perimeter
#   cmake -S examples/cpp -B build-examples -DCMAKE_PREFIX_PATH=/opt/perimeter
#   cmake --build build-examples && build-examples/01_one_control_step
#
# Nothing here but find_package(perimeter): this folder is what a project of
# your own would hold. tests/install/ builds and runs it in the test suite.
cmake_minimum_required(VERSION 3.25)
project(perimeter_examples LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(perimeter 0.1 CONFIG REQUIRED)
message(STATUS "perimeter ${perimeter_VERSION} from ${perimeter_DIR}")

# One robot's command: the controller alone.
add_executable(01_one_control_step 01_one_control_step.cpp)
target_link_libraries(01_one_control_step PRIVATE perimeter::control)

# A scenario file in, a simulated run out.
add_executable(02_simulate_a_team 02_simulate_a_team.cpp)
target_link_libraries(02_simulate_a_team PRIVATE perimeter::io perimeter::sim)

# An expression curve and a hand-written simulation loop.
add_executable(03_custom_curve 03_custom_curve.cpp)
target_link_libraries(03_custom_curve PRIVATE perimeter::control)
