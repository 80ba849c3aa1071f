add_library(perimeter_core INTERFACE)
target_include_directories(perimeter_core INTERFACE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(perimeter_core INTERFACE Eigen3::Eigen)
