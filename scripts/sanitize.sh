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
# fit_cli_test and analysis_cli_test are left to the plain build: they are
# mostly check's and fit's simulations (80-100 s each under the sanitizers),
# code the unit tests and the fuzz targets already run sanitized.
ctest --output-on-failure --parallel "$(nproc)" --timeout 600 -L 'unit|cli|fuzz' \
  -E '^(fit_cli_test|analysis_cli_test)$' "$@" || status=$?
echo "sanitize: ran the sanitizer suite in $((SECONDS - start)) s"
exit $status
