add_library(perimeter_core thread_pool.cpp spatial_hash.cpp)
target_include_directories(perimeter_core PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(perimeter_core PUBLIC Eigen3::Eigen Threads::Threads PRIVATE perimeter_options)

perimeter_add_test(thread_pool_test thread_pool_test.cpp LIBS perimeter_core)
perimeter_add_test(random_test random_test.cpp LIBS perimeter_core)
perimeter_add_test(format_test format_test.cpp LIBS perimeter_core)
perimeter_add_test(spatial_hash_test spatial_hash_test.cpp LIBS perimeter_core)
