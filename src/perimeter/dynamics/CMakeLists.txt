# perimeter_dynamics: quadrotor model, eq. (8) command shaping and the eq. (9)
# on-board SE(3) controller (Sec. 5.1). Pure maths: links only perimeter_core.
add_library(perimeter_dynamics
  quadrotor.cpp
  se3_controller.cpp
  command_shaping.cpp)
target_link_libraries(perimeter_dynamics PUBLIC perimeter_core PRIVATE perimeter_options)

perimeter_add_test(quadrotor_test quadrotor_test.cpp LIBS perimeter_dynamics)
perimeter_add_test(se3_controller_test se3_controller_test.cpp LIBS perimeter_dynamics)
perimeter_add_test(command_shaping_test command_shaping_test.cpp LIBS perimeter_dynamics)

# Speed of step() + controller, off the test path.
find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(quadrotor_benchmark quadrotor_benchmark.cpp)
  target_link_libraries(quadrotor_benchmark PRIVATE perimeter_dynamics benchmark::benchmark perimeter_options)
endif()
