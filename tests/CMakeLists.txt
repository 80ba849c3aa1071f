# Cross-module tests: the end of the dependency chain.
perimeter_add_test(reference_test integration/reference_test.cpp LIBS perimeter_io)
perimeter_add_test(system_test integration/system_test.cpp LIBS perimeter_io)

# The CLI as a user runs it: bad input gets exit 2 and a message naming the field.
add_test(NAME cli_test COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_test.sh $<TARGET_FILE:perimeter>
         ${PROJECT_SOURCE_DIR})
