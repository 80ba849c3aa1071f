# report/: reading run folders back, drawing aids (Gamma traced), plot data,
# MCAP export. Sits above io/ (it reads scenario.yaml through it).
add_library(perimeter_report curve_trace.cpp plot_data.cpp mcap_writer.cpp mcap_export.cpp)
target_link_libraries(perimeter_report PUBLIC perimeter_io PRIVATE perimeter_options nlohmann_json::nlohmann_json)

perimeter_add_test(report_test report_test.cpp LIBS perimeter_report)
