add_executable(perimeter main.cpp)
target_link_libraries(perimeter PRIVATE perimeter_io CLI11::CLI11 perimeter_options)
