#!/usr/bin/env bash
# Sets up (installs what is missing, builds) and runs the whole test suite,
# then the sanitizer build of the unit tests, CLI tests and fuzz runs
# (scripts/sanitize.sh, in build-asan/). The sanitizer build compiles at the
# lowest CPU priority while the plain suite runs (whose tests wait on
# browsers, DDS discovery and timers); then the fleet tests run alone, then
# the sanitizer build's tests.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
mkdir -p build-asan
nice -n 19 bash scripts/sanitize.sh --build-only >build-asan/build.log 2>&1 &
asan_build=$!
status=0
(cd build && ctest --output-on-failure --parallel "$(nproc)" --timeout 600 --label-exclude runtime) || status=1
asan_ok=1
wait "$asan_build" || asan_ok=0
# The fleet tests (label runtime: a world and agent processes over DDS at up
# to 10x real time, compared with `perimeter run` within tolerances) run
# with nothing else on the machine: beside the sanitizer build their agents
# lagged (2026-12-21: 2 of 4 clean-clone runs failed one or two of them).
(cd build && ctest --output-on-failure --timeout 600 --label-regex runtime) || status=1
if [ "$asan_ok" = 1 ]; then
  tail -1 build-asan/build.log
  bash scripts/sanitize.sh --test-only || status=1
else
  echo "test.sh: the sanitizer build failed:"; tail -40 build-asan/build.log
  status=1
fi
exit $status
