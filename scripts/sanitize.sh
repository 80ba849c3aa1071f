#!/usr/bin/env bash
# The sanitizer part of the test suite (run by scripts/test.sh):
# AddressSanitizer + UndefinedBehaviorSanitizer, with float-cast-overflow,
# every report fatal (-fno-sanitize-recover=all), in build-asan/ at -O1. It
# builds and runs the unit tests (ctest -L unit), the CLI scripts (-L cli)
# and the fuzzer's short runs and regression replays (-L fuzz); not the DDS
# runtime, the Python bindings or the browser viewer (docs/fuzzing.md).
# Usage: bash scripts/sanitize.sh [--build-only | --test-only] [CTEST_ARGS...]
set -euo pipefail
cd "$(dirname "$0")/.."
build=1 test=1
case "${1:-}" in
  --build-only) test=0; shift ;;
  --test-only) build=0; shift ;;
esac
if [ "$build" -eq 1 ]; then
  launcher=()
  command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE="-O1 -DNDEBUG" \
    -DPERIMETER_SANITIZE=ON -DPERIMETER_BUILD_PYTHON=OFF -DPERIMETER_BUILD_RUNTIME=OFF "${launcher[@]}" >/dev/null
  start=$SECONDS
  cmake --build build-asan --target sanitizer_suite --parallel "$(nproc)"
  echo "sanitize: built build-asan in $((SECONDS - start)) s"
fi
[ "$test" -eq 1 ] || exit 0
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:strict_string_checks=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
start=$SECONDS
cd build-asan
status=0
# Left to the plain build (they run there on every CI run): fit_cli_test and
# analysis_cli_test (mostly check's and fit's simulations, 80-100 s each
# under the sanitizers), and the unit tests that repeat a whole campaign,
# fit or quadrotor run for a second time to compare bytes or a seeded sweep
# (Fit.SeededRandomStarShaped... 66 s, Campaign.SameBytesOnOneAndTwoThreads
# 49 s, Fit.ExampleSites... 48 s, QuadrotorDeterminism.SameBytesOn... 13 s,
# Campaign.RowsAreConsistent 12 s, Campaign.CheckpointsArePrefixes 11 s of
# CPU under the sanitizers): the code they run is run sanitized by the other
# Fit, Campaign and Quadrotor tests and the fuzz targets, and a second run
# on two threads finds no memory error the first did not (ASan is not a race
# detector).
skip='^(fit_cli_test|analysis_cli_test'
skip+='|Fit\.SeededRandomStarShapedSetsFitAndPassTheCheck|Fit\.ExampleSitesFitWithinTheToleranceAndPassTheCheck'
skip+='|Campaign\.SameBytesOnOneAndTwoThreads|Campaign\.RowsAreConsistent|Campaign\.CheckpointsArePrefixes'
skip+='|QuadrotorDeterminism\.SameBytesOnOneAndTwoThreads)$'
ctest --output-on-failure --parallel "$(nproc)" --timeout 600 -L 'unit|cli|fuzz' -E "$skip" "$@" || status=$?
echo "sanitize: ran the sanitizer suite in $((SECONDS - start)) s"
exit $status
