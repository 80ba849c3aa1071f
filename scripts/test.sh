#!/usr/bin/env bash
# Sets up (installs what is missing, builds) and runs the whole test suite,
# then the sanitizer build of the unit tests, CLI tests and fuzz runs
# (scripts/sanitize.sh, in build-asan/). The sanitizer build compiles at the
# lowest CPU priority while the plain suite runs (whose tests wait on
# browsers, DDS discovery and timers), then its tests run.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
mkdir -p build-asan
nice -n 19 bash scripts/sanitize.sh --build-only >build-asan/build.log 2>&1 &
asan_build=$!
status=0
(cd build && ctest --output-on-failure --parallel "$(nproc)" --timeout 600) || status=1
if wait "$asan_build"; then
  tail -1 build-asan/build.log
  bash scripts/sanitize.sh --test-only || status=1
else
  echo "test.sh: the sanitizer build failed:"; tail -40 build-asan/build.log
  status=1
fi
exit $status
