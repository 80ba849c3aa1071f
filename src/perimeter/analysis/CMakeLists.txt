# perimeter_analysis: the paper's assumptions checked numerically, capacity
# of a curve, curves fitted to sample points (issue 5).
add_library(perimeter_analysis
  level_set.cpp
  check.cpp
  check_assumption2.cpp
  check_assumption3.cpp
  check_region.cpp
  check_report.cpp
  check_simulations.cpp
  capacity.cpp
  fit.cpp
  fit_blobs.cpp
  fit_distance.cpp
  fit_output.cpp
  fit_team.cpp
  fourier_model.cpp
  least_squares.cpp
  polygon.cpp
  site_csv.cpp
  rollout.cpp)
target_link_libraries(perimeter_analysis PUBLIC perimeter_io perimeter_sim PRIVATE perimeter_options nlohmann_json::nlohmann_json)

perimeter_add_test(analysis_test analysis_test.cpp LIBS perimeter_analysis)
perimeter_add_test(fit_test fit_test.cpp LIBS perimeter_analysis)
