#!/usr/bin/env bash
# Sets up (installs what is missing, builds) and runs the whole test suite,
# then the sanitizer build of the unit tests, CLI tests and fuzz runs
# (scripts/sanitize.sh, in build-asan/).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
status=0
(cd build && ctest --output-on-failure --parallel "$(nproc)" --timeout 600) || status=1
bash scripts/sanitize.sh || status=1
exit $status
