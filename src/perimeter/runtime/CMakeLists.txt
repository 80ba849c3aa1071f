# The fleet runtime (docs/runtime.md): one controller process per robot over
# Eclipse Cyclone DDS, ROS 2-compatible types and topic names. Built only
# when CycloneDDS (Debian: cyclonedds-dev, cyclonedds-tools for idlc) is found.
enable_language(C)
# DDS Security files are verified with libcrypto before DDS sees them (security.cpp).
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
idlc_generate(TARGET perimeter_runtime_idl
  FILES ${CMAKE_CURRENT_SOURCE_DIR}/idl/builtin_interfaces.idl
        ${CMAKE_CURRENT_SOURCE_DIR}/idl/std_msgs.idl
        ${CMAKE_CURRENT_SOURCE_DIR}/idl/geometry_msgs.idl
        ${CMAKE_CURRENT_SOURCE_DIR}/idl/perimeter_msgs.idl
        ${CMAKE_CURRENT_SOURCE_DIR}/idl/crazyflie_interfaces.idl
        ${CMAKE_CURRENT_SOURCE_DIR}/idl/px4_msgs.idl
        ${CMAKE_CURRENT_SOURCE_DIR}/idl/px4_msgs_v1_16.idl
        ${CMAKE_CURRENT_SOURCE_DIR}/idl/px4_msgs_v1_18.idl
        ${CMAKE_CURRENT_SOURCE_DIR}/idl/motion_capture_tracking_interfaces.idl
  INCLUDES ${CMAKE_CURRENT_SOURCE_DIR}/idl
  DEFAULT_EXTENSIBILITY final)
# PX4's versioned VehicleStatus (1.16: MESSAGE_VERSION 1, 1.18: 4) has the DDS
# type name of release/1.15's and other fields: each version's C names are
# renamed (the DDS name and type information stay idlc's), px4_versioned.h
# includes them under the same names.
foreach(_v 1_16 1_18)
  set_source_files_properties(${CMAKE_CURRENT_BINARY_DIR}/px4_msgs_v${_v}.c PROPERTIES COMPILE_DEFINITIONS
    "px4_msgs_msg_dds__VehicleStatus_=px4_v${_v}_VehicleStatus_;px4_msgs_msg_dds__VehicleStatus__desc=px4_v${_v}_VehicleStatus__desc")
endforeach()

add_library(perimeter_runtime faults.cpp flight_ops.cpp frames.cpp transport.cpp agent.cpp world.cpp world_bodies.cpp launch.cpp security.cpp profiles.cpp profile_agents.cpp profile_worlds.cpp)
target_link_libraries(perimeter_runtime
  PUBLIC perimeter_io perimeter_sensing
  PRIVATE perimeter_runtime_idl CycloneDDS::ddsc OpenSSL::Crypto nlohmann_json::nlohmann_json perimeter_options)

perimeter_add_test(faults_test faults_test.cpp LIBS perimeter_runtime)
perimeter_add_test(agent_core_test agent_core_test.cpp LIBS perimeter_runtime)
perimeter_add_test(flight_ops_test flight_ops_test.cpp LIBS perimeter_runtime)
# The profiles through DDS in one process (loopback, topics prefixed unittest).
# Its cases share one DDS domain and the upstream topic names: one at a time.
perimeter_add_test(profiles_test profiles_test.cpp LIBS perimeter_runtime LOCK dds_domain_69)
# It reads the PX4 descriptors (px4_versioned.h): the generated headers, not their sources again.
if(TARGET profiles_test)  # PERIMETER_BUILD_TESTS=OFF builds no test
  target_include_directories(profiles_test PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
  target_link_libraries(profiles_test PRIVATE CycloneDDS::ddsc)
endif()

# The runtime as a user runs it (tests/runtime/runtime_test.sh): each case
# on its own DDS domain, loopback only; every process is cleaned up.
if(PERIMETER_BUILD_TESTS)
  set(_domain 71)
  foreach(_case converge kill_restart blackout faults signals quadrotor flight flight_failsafe flight_stop)
    add_test(NAME runtime_${_case}
             COMMAND bash ${PROJECT_SOURCE_DIR}/tests/runtime/runtime_test.sh $<TARGET_FILE:perimeter>
                     ${PROJECT_SOURCE_DIR} ${_case} ${_domain} $<TARGET_FILE:dds_inject>)
    set_tests_properties(runtime_${_case} PROPERTIES TIMEOUT 180 LABELS runtime RESOURCE_LOCK perimeter_dds RUN_SERIAL TRUE)
    math(EXPR _domain "${_domain} + 1")
  endforeach()
  # An independent discovery reader (plain C, Cyclone only, no project code).
  add_executable(dds_topics ${PROJECT_SOURCE_DIR}/tests/runtime/dds_topics.c)
  target_link_libraries(dds_topics PRIVATE CycloneDDS::ddsc)
  add_test(NAME runtime_topics
           COMMAND bash ${PROJECT_SOURCE_DIR}/tests/runtime/runtime_test.sh $<TARGET_FILE:perimeter>
                   ${PROJECT_SOURCE_DIR} topics ${_domain} $<TARGET_FILE:dds_topics>)
  set_tests_properties(runtime_topics PROPERTIES TIMEOUT 60 LABELS runtime RESOURCE_LOCK perimeter_dds RUN_SERIAL TRUE)

  # The vehicle-stack profiles end to end (docs/flying.md, "Profiles"): one
  # combined flight each, on domains 215..217 (+ 3 x (pid % 6) in the script).
  set(_pdomain 215)
  foreach(_profile crazyswarm2 px4 mocap)
    add_test(NAME runtime_profile_${_profile}
             COMMAND bash ${PROJECT_SOURCE_DIR}/tests/runtime/runtime_test.sh $<TARGET_FILE:perimeter>
                     ${PROJECT_SOURCE_DIR} profile_${_profile} ${_pdomain} $<TARGET_FILE:dds_topics>)
    set_tests_properties(runtime_profile_${_profile} PROPERTIES TIMEOUT 120 LABELS runtime RESOURCE_LOCK perimeter_dds RUN_SERIAL TRUE)
    math(EXPR _pdomain "${_pdomain} + 1")
  endforeach()

  # Even spacing over DDS (docs/spacing.md, "Fleet runtime"), on domains 50
  # to 53 (+ 4 x (pid % 4) in the script).
  set(_sdomain 50)
  foreach(_case spacing spacing_kill spacing_quadrotor spacing_faults)
    add_test(NAME runtime_${_case}
             COMMAND bash ${PROJECT_SOURCE_DIR}/tests/runtime/runtime_test.sh $<TARGET_FILE:perimeter>
                     ${PROJECT_SOURCE_DIR} ${_case} ${_sdomain} $<TARGET_FILE:dds_inject>)
    set_tests_properties(runtime_${_case} PROPERTIES TIMEOUT 120 LABELS runtime RESOURCE_LOCK perimeter_dds RUN_SERIAL TRUE)
    math(EXPR _sdomain "${_sdomain} + 1")
  endforeach()

  # DDS Security (tests/runtime/security_test.sh): an intruder in plain C
  # (Cyclone + the IDL only) that fakes robot 0's pose.
  add_executable(dds_inject ${PROJECT_SOURCE_DIR}/tests/runtime/dds_inject.c)
  target_link_libraries(dds_inject PRIVATE perimeter_runtime_idl CycloneDDS::ddsc)
  math(EXPR _domain "${_domain} + 1")
  foreach(_case secure insecure fail_closed)
    add_test(NAME runtime_security_${_case}
             COMMAND bash ${PROJECT_SOURCE_DIR}/tests/runtime/security_test.sh $<TARGET_FILE:perimeter>
                     ${PROJECT_SOURCE_DIR} ${_case} ${_domain} $<TARGET_FILE:dds_inject> $<TARGET_FILE:dds_topics>)
    set_tests_properties(runtime_security_${_case} PROPERTIES TIMEOUT 180 LABELS runtime RESOURCE_LOCK perimeter_dds RUN_SERIAL TRUE)
    math(EXPR _domain "${_domain} + 1")
  endforeach()
  # Multi-host on one machine: world and agents in their own network
  # namespaces over a bridge (root only; exit 77 = skipped otherwise).
  foreach(_mode plain secure)
    add_test(NAME runtime_netns_${_mode}
             COMMAND bash ${PROJECT_SOURCE_DIR}/tests/runtime/netns_test.sh $<TARGET_FILE:perimeter>
                     ${PROJECT_SOURCE_DIR} ${_domain} ${_mode})
    set_tests_properties(runtime_netns_${_mode} PROPERTIES TIMEOUT 180 LABELS runtime RESOURCE_LOCK perimeter_dds RUN_SERIAL TRUE
                         SKIP_RETURN_CODE 77)
    math(EXPR _domain "${_domain} + 1")
  endforeach()
endif()
# transport.cpp's Transport::Impl holds types of the file's anonymous
# namespace: compiled on its own (in a unity batch GCC warns that Impl, then
# seen as declared in an included file, has members of internal linkage).
set_source_files_properties(transport.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
