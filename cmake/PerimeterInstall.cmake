# SPDX-License-Identifier: MIT
# The installed CMake package (issue 15, item 8): `cmake --install <build>`
# puts the module libraries, their headers (include/perimeter/<module>/) and
# a package that `find_package(perimeter CONFIG)` reads:
#
#   perimeter::<module>   one imported target per library under src/perimeter/
#                         (perimeter_<module> -> perimeter::<module>: core, curve,
#                         control, dynamics, metrics, config, sim, io, report,
#                         view, analysis, campaign)
#   perimeter::perimeter  all of them
#
# Included by the top-level CMakeLists.txt after every module is added. The
# modules are found here, not listed: every library target of every
# src/perimeter/<module>/ folder is packaged, so a new module (or a new
# library in one) is exported without an edit here. testing/ (header-only,
# no target: the lemmas' invariant checks, for users' own curves) is
# installed beside the other headers. Left out: runtime/ (the DDS fleet runtime): its
# interface is the processes `perimeter agent/world/launch`; packaging it
# would bring CycloneDDS, OpenSSL and the IDL-generated library into every
# consumer.
# Tests (tests/install/) build examples/cpp/ against an installed copy.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(PERIMETER_PACKAGE_EXCLUDED_MODULES runtime)
set(PERIMETER_PACKAGE_HEADER_ONLY_MODULES testing)  # folders without a CMakeLists.txt: headers only
set(PERIMETER_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/perimeter)

# The libraries of every added src/perimeter/<module>/ folder.
set(_perimeter_package_targets "")
set(_perimeter_export_names "")
set(_perimeter_package_modules "")
get_property(_perimeter_subdirs DIRECTORY ${PROJECT_SOURCE_DIR} PROPERTY SUBDIRECTORIES)
foreach(_dir IN LISTS _perimeter_subdirs)
  cmake_path(GET _dir PARENT_PATH _parent)
  cmake_path(GET _dir FILENAME _module)
  if(NOT _parent STREQUAL "${PROJECT_SOURCE_DIR}/src/perimeter" OR _module IN_LIST PERIMETER_PACKAGE_EXCLUDED_MODULES)
    continue()
  endif()
  list(APPEND _perimeter_package_modules ${_module})
  get_property(_targets DIRECTORY ${_dir} PROPERTY BUILDSYSTEM_TARGETS)
  foreach(_t IN LISTS _targets)
    get_target_property(_type ${_t} TYPE)
    if(_type MATCHES "^(STATIC|SHARED|OBJECT|INTERFACE)_LIBRARY$" AND _t MATCHES "^perimeter_")
      list(APPEND _perimeter_package_targets ${_t})
    endif()
  endforeach()
endforeach()

# perimeter_<name> -> perimeter::<name>. Include directories given as source
# paths (core/: PROJECT_SOURCE_DIR/src) are build-tree only; the installed
# targets find the headers in include/ (the same "perimeter/<module>/x.hpp").
foreach(_t IN LISTS _perimeter_package_targets)
  string(REGEX REPLACE "^perimeter_" "" _name ${_t})
  set_target_properties(${_t} PROPERTIES EXPORT_NAME ${_name})
  list(APPEND _perimeter_export_names perimeter::${_name})
  get_target_property(_dirs ${_t} INTERFACE_INCLUDE_DIRECTORIES)
  if(_dirs)
    set(_wrapped "")
    foreach(_d IN LISTS _dirs)
      if(_d MATCHES "^\\$<")
        list(APPEND _wrapped "${_d}")
      else()
        list(APPEND _wrapped "$<BUILD_INTERFACE:${_d}>")
      endif()
    endforeach()
    list(APPEND _wrapped "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>")
    set_property(TARGET ${_t} PROPERTY INTERFACE_INCLUDE_DIRECTORIES "${_wrapped}")
  endif()
endforeach()

# The project's warning and floating-point rules: linked privately by every
# library, so a static library's export names it (as $<LINK_ONLY:...>, it
# gives the consumer nothing but the sanitizer link flags of a
# PERIMETER_SANITIZE build).
set_target_properties(perimeter_options PROPERTIES EXPORT_NAME options)

# perimeter::perimeter: every packaged module.
add_library(perimeter_package INTERFACE)
set_target_properties(perimeter_package PROPERTIES EXPORT_NAME perimeter)
target_link_libraries(perimeter_package INTERFACE ${_perimeter_package_targets})

install(TARGETS ${_perimeter_package_targets} perimeter_options perimeter_package
        EXPORT perimeterTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
foreach(_module IN LISTS _perimeter_package_modules PERIMETER_PACKAGE_HEADER_ONLY_MODULES)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/src/perimeter/${_module}/
          DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/perimeter/${_module}
          FILES_MATCHING PATTERN "*.hpp" PATTERN "*.h"
          PATTERN "*_test*" EXCLUDE
          PATTERN "*_internal.hpp" EXCLUDE)  # private to their module (expression, fit, check, scenario)
endforeach()
install(EXPORT perimeterTargets NAMESPACE perimeter:: DESTINATION ${PERIMETER_INSTALL_CMAKEDIR})

# The packages the exported targets name, each found in perimeterConfig.cmake
# with find_dependency (a static library's private dependencies are named too).
set(_perimeter_known_dependencies
  "Eigen3::Eigen=Eigen3 3.4 NO_MODULE"
  "Threads::Threads=Threads"
  "hwy::hwy=HWY 1.0"
  "yaml-cpp=yaml-cpp"
  "nlohmann_json::nlohmann_json=nlohmann_json 3")
set(PERIMETER_PACKAGE_DEPENDENCIES "")
foreach(_t IN LISTS _perimeter_package_targets)
  get_target_property(_libs ${_t} INTERFACE_LINK_LIBRARIES)
  if(NOT _libs)
    continue()
  endif()
  foreach(_lib IN LISTS _libs)
    string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" _lib "${_lib}")
    set(_imported FALSE)
    if(TARGET ${_lib})
      get_target_property(_imported ${_lib} IMPORTED)
    elseif(_lib MATCHES "::")
      set(_imported TRUE)  # an imported target found in a module's own directory
    endif()
    if(NOT _imported)
      continue()  # a project target (exported above) or a plain library name
    endif()
    set(_found "")
    foreach(_pair IN LISTS _perimeter_known_dependencies)
      string(REPLACE "=" ";" _pair "${_pair}")
      list(GET _pair 0 _target)
      list(GET _pair 1 _package)
      if(_lib STREQUAL _target)
        set(_found "${_package}")
      endif()
    endforeach()
    if(_found STREQUAL "")
      message(WARNING "cmake/PerimeterInstall.cmake: ${_t} links ${_lib}, which perimeterConfig.cmake does not find: "
                      "add its package to _perimeter_known_dependencies")
    elseif(NOT "find_dependency(${_found})" IN_LIST PERIMETER_PACKAGE_DEPENDENCIES)
      list(APPEND PERIMETER_PACKAGE_DEPENDENCIES "find_dependency(${_found})")
    endif()
  endforeach()
endforeach()
list(SORT PERIMETER_PACKAGE_DEPENDENCIES)
list(JOIN PERIMETER_PACKAGE_DEPENDENCIES "\n" PERIMETER_PACKAGE_DEPENDENCIES)

list(APPEND _perimeter_export_names perimeter::perimeter)
list(JOIN _perimeter_export_names ", " PERIMETER_PACKAGE_EXPORT_NAMES)
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/perimeterConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/cmake/perimeterConfig.cmake
                              INSTALL_DESTINATION ${PERIMETER_INSTALL_CMAKEDIR})
# 0.x: a minor version may change the interface.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/cmake/perimeterConfigVersion.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/cmake/perimeterConfig.cmake ${PROJECT_BINARY_DIR}/cmake/perimeterConfigVersion.cmake
        DESTINATION ${PERIMETER_INSTALL_CMAKEDIR})

unset(_perimeter_subdirs)
unset(_perimeter_package_modules)
