# Benchmarks: built with the project, never run as tests. They report
# throughput; results worth keeping go to benchmarks/results/.
find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(controller_benchmark controller_benchmark.cpp)
  target_link_libraries(controller_benchmark PRIVATE perimeter_control benchmark::benchmark perimeter_options)
endif()
