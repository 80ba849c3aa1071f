add_library(perimeter_io input_file.cpp yaml_reader.cpp scenario.cpp scenario_team.cpp scenario_validate.cpp scenario_write.cpp scenario_fields.cpp scenario_rules.cpp team_layout.cpp team_file.cpp output_estimate.cpp positions_csv.cpp run_folder_write.cpp run_folder_read.cpp trajectory_bin.cpp)
# A scenario's run, as `perimeter run` and Python's perimeter.run make it.
target_sources(perimeter_io PRIVATE scenario_run.cpp)
# The scenario's flight: section (docs/flying.md).
target_sources(perimeter_io PRIVATE scenario_flight.cpp)
target_link_libraries(perimeter_io PUBLIC perimeter_sim yaml-cpp PRIVATE perimeter_options nlohmann_json::nlohmann_json)

perimeter_add_test(scenario_test scenario_test.cpp LIBS perimeter_io)
perimeter_add_test(team_layout_test team_layout_test.cpp LIBS perimeter_io)
perimeter_add_test(trajectory_bin_test trajectory_bin_test.cpp LIBS perimeter_io)
perimeter_add_test(run_folder_test run_folder_test.cpp LIBS perimeter_io)
perimeter_add_test(team_file_test team_file_test.cpp LIBS perimeter_io)
perimeter_add_test(scenario_fields_test scenario_fields_test.cpp LIBS perimeter_io)
perimeter_add_test(scenario_rules_test scenario_rules_test.cpp LIBS perimeter_io)
