# The sensing layer (issue 15, item 3): what robot i detects of robot j
# (range, noise, dropout, delay, rate) between the world and each controller.
add_library(perimeter_sensing sensor.cpp registry.cpp gaussian_model.cpp)
target_link_libraries(perimeter_sensing PUBLIC perimeter_config PRIVATE perimeter_options)

perimeter_add_test(sensing_test sensing_test.cpp LIBS perimeter_sensing)
