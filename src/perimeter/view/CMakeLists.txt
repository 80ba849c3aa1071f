# The browser viewer's server side: a static HTTP server and the run
# folder as frames and a scene (perimeter view).
add_library(perimeter_view http_server.cpp run_scene.cpp)
target_link_libraries(perimeter_view PUBLIC perimeter_io Threads::Threads PRIVATE perimeter_options nlohmann_json::nlohmann_json)

perimeter_add_test(http_server_test http_server_test.cpp LIBS perimeter_view)
perimeter_add_test(run_scene_test run_scene_test.cpp LIBS perimeter_view)
