# The CLI: main.cpp plus one cmd_<name>.cpp per subcommand (each registers
# itself with PERIMETER_COMMAND, see command.hpp).
file(GLOB PERIMETER_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_executable(perimeter main.cpp ${PERIMETER_COMMAND_SOURCES})
target_include_directories(perimeter PRIVATE ${PROJECT_SOURCE_DIR})
# build/perimeter: the path the README uses.
set_target_properties(perimeter PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_link_libraries(perimeter PRIVATE perimeter_io CLI11::CLI11 perimeter_options)
install(TARGETS perimeter RUNTIME DESTINATION bin)
