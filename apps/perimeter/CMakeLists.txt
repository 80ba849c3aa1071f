# The CLI: main.cpp plus one cmd_<name>.cpp per subcommand (each registers
# itself with PERIMETER_COMMAND, see command.hpp).
file(GLOB PERIMETER_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_executable(perimeter main.cpp ${PERIMETER_COMMAND_SOURCES})
target_include_directories(perimeter PRIVATE ${PROJECT_SOURCE_DIR})
# build/perimeter: the path the README uses.
set_target_properties(perimeter PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
# Every TU that includes CLI11 (2.1, header-only) pays ~6-9 s of CPU for it
# (its validators are namespace-scope objects built in every TU): the
# subcommands are compiled in two unity batches instead of 17 TUs.
set_target_properties(perimeter PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 9)
target_link_libraries(perimeter PRIVATE perimeter_io perimeter_analysis perimeter_campaign perimeter_report perimeter_view CLI11::CLI11 perimeter_options)
# `perimeter plot` finds its drawing script installed (PREFIX/share/perimeter/)
# or, in a build tree, in the sources.
target_compile_definitions(perimeter PRIVATE
  PERIMETER_PLOT_SCRIPT_SOURCE="${PROJECT_SOURCE_DIR}/tools/plot/perimeter_plot.py"
  PERIMETER_VERSION="${PROJECT_VERSION}")
install(FILES ${PROJECT_SOURCE_DIR}/tools/plot/perimeter_plot.py DESTINATION share/perimeter)
install(TARGETS perimeter RUNTIME DESTINATION bin)
# The fleet runtime's commands (agent, world, launch) when it is built.
if(TARGET perimeter_runtime)
  target_link_libraries(perimeter PRIVATE perimeter_runtime)
  target_compile_definitions(perimeter PRIVATE PERIMETER_HAVE_RUNTIME=1)
endif()
