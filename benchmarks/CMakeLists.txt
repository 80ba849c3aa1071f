# Benchmarks: built with the project, never run as timed tests. They report
# throughput; results worth keeping go to benchmarks/results/.
find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(controller_benchmark controller_benchmark.cpp)
  target_link_libraries(controller_benchmark PRIVATE perimeter_control benchmark::benchmark perimeter_options)
  add_executable(surveillance_benchmark surveillance_benchmark.cpp)
  target_link_libraries(surveillance_benchmark PRIVATE perimeter_metrics benchmark::benchmark perimeter_options)
endif()

# Issue 16's even-spacing figures (docs/spacing.md, benchmarks/results/issue16_spacing_*.md).
add_executable(spacing_benchmark spacing_benchmark.cpp)
target_link_libraries(spacing_benchmark PRIVATE perimeter_io perimeter_options)

# The independent vectorised numpy swarm (benchmarks/numpy_swarm.py, the
# baseline of issue 4's comparison) gives the same commands as `perimeter
# control` (1e-9 relative); its timing run is `numpy_swarm.py PERIMETER bench`.
add_test(NAME numpy_reference_test
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/numpy_swarm.py $<TARGET_FILE:perimeter> check)
