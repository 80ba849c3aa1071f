# The scenario's plain data (robots, run length, vehicle, pipeline, model):
# no simulator here, so that readers, agents and simulators share it.
add_library(perimeter_config run_config.cpp sensing_config.cpp flight_config.cpp spacing_config.cpp surveillance_config.cpp)
target_link_libraries(perimeter_config PUBLIC perimeter_control perimeter_dynamics PRIVATE perimeter_options)
# Not a unity build: its files each define fail() and num() for their own
# section's messages (pipeline., sensing., flight.).
set_target_properties(perimeter_config PROPERTIES UNITY_BUILD OFF)
