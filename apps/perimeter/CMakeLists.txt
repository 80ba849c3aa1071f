add_executable(perimeter main.cpp)
# build/perimeter: the path the README uses.
set_target_properties(perimeter PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_link_libraries(perimeter PRIVATE perimeter_io CLI11::CLI11 perimeter_options)
install(TARGETS perimeter RUNTIME DESTINATION bin)
