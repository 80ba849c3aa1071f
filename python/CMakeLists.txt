# SPDX-License-Identifier: MIT
# Python bindings: the package `perimeter` (perimeter/__init__.py + the
# pybind11 extension perimeter/_perimeter*.so + type stubs) for Debian's
# system python3 (/usr/bin/python3) with Debian's numpy. No PyPI.
#
# The package is assembled in ${PROJECT_BINARY_DIR}/python/perimeter/ so that
# PYTHONPATH=${PROJECT_BINARY_DIR}/python imports the build tree (the tests
# do that), and installed with `cmake --install <build> --component python`.

# Debian's interpreter, not the first python3 on PATH (another interpreter
# without Debian's packages): the module's ABI must match /usr/bin/python3.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module NumPy QUIET)
find_package(pybind11 2.6 CONFIG QUIET)
if(NOT Python3_FOUND OR NOT Python3_NumPy_FOUND OR NOT pybind11_FOUND)
  message(STATUS "perimeter: Python bindings skipped (need python3-dev, python3-numpy and pybind11-dev for "
                 "${Python3_EXECUTABLE})")
  return()
endif()
message(STATUS "perimeter: Python bindings for ${Python3_EXECUTABLE} (Python ${Python3_VERSION}, "
               "numpy ${Python3_NumPy_VERSION}, pybind11 ${pybind11_VERSION})")

# The static module libraries end up inside a shared object: compile every
# static library that perimeter_io pulls in (walked through the link graph,
# so that modules added later are covered) as position-independent code.
function(perimeter_python_make_pic target)
  if(NOT TARGET ${target})
    return()
  endif()
  get_property(done GLOBAL PROPERTY PERIMETER_PY_PIC_DONE)
  if(target IN_LIST done)
    return()
  endif()
  set_property(GLOBAL APPEND PROPERTY PERIMETER_PY_PIC_DONE ${target})
  get_target_property(type ${target} TYPE)
  get_target_property(imported ${target} IMPORTED)
  if(imported)
    return()
  endif()
  if(type STREQUAL "STATIC_LIBRARY" OR type STREQUAL "OBJECT_LIBRARY")
    set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  endif()
  set(deps "")
  if(NOT type STREQUAL "INTERFACE_LIBRARY")
    get_target_property(link ${target} LINK_LIBRARIES)
    if(link)
      list(APPEND deps ${link})
    endif()
  endif()
  get_target_property(ilink ${target} INTERFACE_LINK_LIBRARIES)
  if(ilink)
    list(APPEND deps ${ilink})
  endif()
  foreach(d ${deps})
    string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" d "${d}")
    perimeter_python_make_pic(${d})
  endforeach()
endfunction()
perimeter_python_make_pic(perimeter_io)

set(PERIMETER_PY_PACKAGE_DIR ${PROJECT_BINARY_DIR}/python/perimeter)

# No link-time optimisation (pybind11_add_module's default when this is not
# defined): the module's code is the same libraries the CLI runs, and the
# LTO link cost ~30 s of CPU a build.
set(CMAKE_INTERPROCEDURAL_OPTIMIZATION OFF)
pybind11_add_module(_perimeter MODULE
  src/module.cpp
  src/bind_curve.cpp
  src/bind_control.cpp
  src/bind_sim.cpp
  src/bind_dynamics.cpp
  src/bind_run_folder.cpp)
target_link_libraries(_perimeter PRIVATE perimeter_io perimeter_options)
# pybind11's headers trip -Wshadow/-Wconversion; our own code is still checked
# by the same warnings through perimeter_options.
target_include_directories(_perimeter SYSTEM PRIVATE ${pybind11_INCLUDE_DIRS})
set_target_properties(_perimeter PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PERIMETER_PY_PACKAGE_DIR})
# pybind11 is heavy to parse: the bindings compile as two unity batches.
set_target_properties(_perimeter PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 3)

# Pure-Python part and stubs beside the extension (copied at configure time;
# CMake re-runs when they change).
set(PERIMETER_PY_FILES __init__.py _perimeter.pyi py.typed trajectory.py)
foreach(f ${PERIMETER_PY_FILES})
  configure_file(perimeter/${f} ${PERIMETER_PY_PACKAGE_DIR}/${f} COPYONLY)
endforeach()

# Install into Debian's site directory for local packages, which Debian's
# python3 has on sys.path (/usr/local/lib/python3.11/dist-packages with the
# default prefix /usr/local on Debian 12).
set(PERIMETER_PYTHON_INSTALL_DIR "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages" CACHE STRING
    "Where `cmake --install <build> --component python` puts the package (relative to CMAKE_INSTALL_PREFIX)")
install(TARGETS _perimeter LIBRARY DESTINATION ${PERIMETER_PYTHON_INSTALL_DIR}/perimeter COMPONENT python)
foreach(f ${PERIMETER_PY_FILES})
  install(FILES perimeter/${f} DESTINATION ${PERIMETER_PYTHON_INSTALL_DIR}/perimeter COMPONENT python)
endforeach()

if(PERIMETER_BUILD_TESTS)
  # pytest with Debian's interpreter on the BUILD TREE's package (never an
  # installed copy: conftest.py checks where `perimeter` was imported from).
  # One ctest per file so that ctest -j2 runs them side by side.
  set(PERIMETER_PY_TEST_ENV
      "PYTHONPATH=${PROJECT_BINARY_DIR}/python"
      "PYTHONDONTWRITEBYTECODE=1"
      "PERIMETER_CLI=$<TARGET_FILE:perimeter>"
      "PERIMETER_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
      "PERIMETER_PY_BUILD_DIR=${PERIMETER_PY_PACKAGE_DIR}"
      "PERIMETER_BUILD_DIR=${PROJECT_BINARY_DIR}"
      "PERIMETER_CMAKE=${CMAKE_COMMAND}"
      "PERIMETER_PY_INSTALL_DIR=${CMAKE_INSTALL_PREFIX}/${PERIMETER_PYTHON_INSTALL_DIR}")
  file(GLOB PERIMETER_PY_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)
  foreach(test_file ${PERIMETER_PY_TESTS})
    get_filename_component(name ${test_file} NAME_WE)
    add_test(NAME python_${name}
             COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${test_file}
             WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    set_tests_properties(python_${name} PROPERTIES ENVIRONMENT "${PERIMETER_PY_TEST_ENV}")
  endforeach()
endif()
