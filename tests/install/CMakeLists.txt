# SPDX-License-Identifier: MIT
# The installed package (cmake/PerimeterInstall.cmake): `cmake --install` of
# this build into a temporary prefix, examples/cpp/ configured, built
# (--parallel 2) and run against it, their output checked against the
# reference cases, the installed CLI and hand-derived values. LABELS install:
# not part of the sanitizer build's `unit|cli|fuzz` (it needs a complete
# build: everything `cmake --install` copies).
add_test(NAME install_examples_test
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/install_examples_test.py
                 --build ${PROJECT_BINARY_DIR} --source ${PROJECT_SOURCE_DIR}
                 --cmake ${CMAKE_COMMAND} --generator ${CMAKE_GENERATOR} --make-program "${CMAKE_MAKE_PROGRAM}"
                 --cxx "${CMAKE_CXX_COMPILER}" --build-type "${CMAKE_BUILD_TYPE}"
                 --launcher "${CMAKE_CXX_COMPILER_LAUNCHER}")
set_tests_properties(install_examples_test PROPERTIES LABELS install TIMEOUT 300)
