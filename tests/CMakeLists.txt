# Cross-module tests: the end of the dependency chain.
perimeter_add_test(reference_test integration/reference_test.cpp LIBS perimeter_io)
perimeter_add_test(system_test integration/system_test.cpp LIBS perimeter_io)
perimeter_add_test(tie_test integration/tie_test.cpp LIBS perimeter_io)
perimeter_add_test(spacing_test integration/spacing_test.cpp LIBS perimeter_io)

# The CLI as a user runs it: bad input gets exit 2 and a message naming the field.
add_test(NAME cli_test COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_test.sh $<TARGET_FILE:perimeter>
         ${PROJECT_SOURCE_DIR})

# Every shipped scenario's run folder, byte for byte against the digests
# recorded before the simulation core was unified (issue 15), on 1 and 2
# threads (run_digests.py --large adds the 10^6-robot scenario).
add_test(NAME run_digests_test
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/integration/run_digests.py $<TARGET_FILE:perimeter>)

# docs/scenario_fields.md is `perimeter schema`'s output (the one field list, issue 15).
add_test(NAME scenario_fields_doc_test
         COMMAND bash -c "\"$0\" schema | diff -u \"$1\" - && echo 'docs/scenario_fields.md is up to date' || { echo 'regenerate: build/perimeter schema > docs/scenario_fields.md'; exit 1; }"
                 $<TARGET_FILE:perimeter> ${PROJECT_SOURCE_DIR}/docs/scenario_fields.md)
set_tests_properties(scenario_fields_doc_test PROPERTIES LABELS cli)

# The README's "What the default run shows" block against `perimeter run`.
add_test(NAME readme_default_run_test
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/integration/readme_default_run.py $<TARGET_FILE:perimeter>)

# An independent plain-Python controller (hand-derived gradients) against
# `perimeter control`, with Debian's system python3 (no packages needed).
add_test(NAME independent_controller_test
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/independent/independent_controller.py $<TARGET_FILE:perimeter>)

# The Sec. 5 experiments through the quadrotor pipeline (Fig. 8, determinism, scenario sections).
perimeter_add_test(quadrotor_system_test integration/quadrotor_system_test.cpp LIBS perimeter_io)

# `perimeter plot`, `run --plot` and `export --mcap` (read back by npm's
# @mcap/core from tools/npm/) as a user runs them.
add_test(NAME report_cli_test COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/report/report_cli_test.sh
         $<TARGET_FILE:perimeter> ${PROJECT_SOURCE_DIR})
set_tests_properties(report_cli_test PROPERTIES TIMEOUT 300)

# The browser viewer end to end: `perimeter view` in real headless Chromium
# (Debian's /usr/bin/chromium, driven by playwright-core from viewer/node_modules).
add_test(NAME viewer_test COMMAND node ${CMAKE_CURRENT_SOURCE_DIR}/viewer/viewer_test.mjs $<TARGET_FILE:perimeter>
         ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/viewer_out small)
add_test(NAME viewer_large_test COMMAND node ${CMAKE_CURRENT_SOURCE_DIR}/viewer/viewer_test.mjs $<TARGET_FILE:perimeter>
         ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/viewer_out large)
set_tests_properties(viewer_test viewer_large_test PROPERTIES TIMEOUT 200 RESOURCE_LOCK chromium)

# `perimeter check` and `perimeter capacity` (issue 5) as a user runs them.
add_test(NAME analysis_cli_test COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/analysis_cli_test.sh $<TARGET_FILE:perimeter>
         ${PROJECT_SOURCE_DIR})

# `perimeter fit` (issue 5): example sites fitted, checked and run; bad samples get exit 2.
add_test(NAME fit_cli_test COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/fit_cli_test.sh $<TARGET_FILE:perimeter>
         ${PROJECT_SOURCE_DIR})
set_tests_properties(fit_cli_test PROPERTIES TIMEOUT 300)

# `perimeter run --trajectory csv|binary|none` (issue 4): trajectory.bin equals trajectory.csv bit for bit;
# plot, export --mcap and view read either.
add_test(NAME trajectory_cli_test COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/trajectory_cli_test.sh $<TARGET_FILE:perimeter>
         ${PROJECT_SOURCE_DIR})
set_tests_properties(trajectory_cli_test PROPERTIES TIMEOUT 120)

# Fuzzing (docs/fuzzing.md): perimeter_fuzz, a seeded mutation fuzzer over
# the input surfaces (expressions, scenarios, positions and sites CSV, both
# trajectory formats, team files). A short bounded run per target, and every input it
# ever found (tests/fuzz/regressions/TARGET/) replayed. Under the sanitizer
# build (scripts/test.sh: build-asan) a report fails the test.
set(PERIMETER_FUZZ_TARGETS expression scenario positions_csv sites_csv fit trajectory_csv trajectory_bin team_csv team_npy)
set(PERIMETER_FUZZ_RUNS 4000 CACHE STRING "Mutants per fuzz target in the suite's short run")
add_executable(perimeter_fuzz fuzz/fuzz_driver.cpp fuzz/fuzz_targets.cpp)
target_link_libraries(perimeter_fuzz PRIVATE perimeter_io perimeter_report perimeter_view perimeter_analysis
                      perimeter_options)
target_compile_definitions(perimeter_fuzz PRIVATE PERIMETER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
foreach(t IN LISTS PERIMETER_FUZZ_TARGETS)
  set(runs ${PERIMETER_FUZZ_RUNS})
  if(t STREQUAL "fit")  # a fit takes ~10-30 ms: 1/20 of the mutants
    math(EXPR runs "${PERIMETER_FUZZ_RUNS} / 20")
  endif()
  add_test(NAME fuzz_${t}
           COMMAND perimeter_fuzz ${t} --runs ${runs} --seconds 60 --seed 1 --timeout 30
                   --artifacts ${CMAKE_CURRENT_BINARY_DIR})
  add_test(NAME fuzz_regressions_${t}
           COMMAND perimeter_fuzz ${t} --timeout 30 --artifacts ${CMAKE_CURRENT_BINARY_DIR}
                   --replay ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/regressions/${t})
  set_tests_properties(fuzz_${t} fuzz_regressions_${t} PROPERTIES TIMEOUT 120 LABELS fuzz)
endforeach()

# Issue 14's reproducers through the CLI: limits up front, overflow refused,
# names that would leave runs/, damaged trajectories, deep YAML.
add_test(NAME robustness_cli_test COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/robustness_cli_test.sh
         $<TARGET_FILE:perimeter> ${PROJECT_SOURCE_DIR})
set_tests_properties(robustness_cli_test PROPERTIES TIMEOUT 300)

# The scenario's sensing section (docs/sensing.md): bad values, write-back, threads, check's caveat.
add_test(NAME sensing_cli_test COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/sensing_cli_test.sh $<TARGET_FILE:perimeter>)
set_tests_properties(sensing_cli_test PROPERTIES TIMEOUT 120)
add_test(NAME surveillance_cli_test COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/surveillance_cli_test.sh $<TARGET_FILE:perimeter>)
set_tests_properties(surveillance_cli_test PROPERTIES TIMEOUT 120)

# LABELS cli: the CLI scripts the sanitizer build (scripts/test.sh) runs too.
set_tests_properties(cli_test analysis_cli_test fit_cli_test trajectory_cli_test robustness_cli_test sensing_cli_test
                     surveillance_cli_test PROPERTIES LABELS cli)

# The installed package: `cmake --install` into a temporary prefix, examples/cpp/ built against it (LABELS install).
add_subdirectory(install)
