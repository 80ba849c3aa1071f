#!/usr/bin/env bash
# Installs the build dependencies (Debian 12 packages) and builds perimeter
# in ./build. Safe to run again: installs only what is missing.
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(
  build-essential cmake ninja-build pkg-config python3
  libeigen3-dev libyaml-cpp-dev libcli11-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libhwy-dev   # Highway: the engine's vectorised pass 2, dispatched at run time (docs/performance.md)
  pybind11-dev python3-dev python3-numpy python3-pytest   # Python bindings (python/) and their tests
  cyclonedds-dev cyclonedds-tools procps
  openssl libssl-dev iproute2   # runtime: DDS Security files (security init, verification), netns test
  python3-cryptography   # runtime: the security test forges an expired certificate (tests/runtime/security_test.sh)
  chromium   # the viewer's end-to-end test (tests/viewer/), headless
  python3-matplotlib   # `perimeter plot` draws with it and python3-numpy (/usr/bin/python3)
)
# Node for the MCAP read-back test (tests/mcap/): Debian's when none is there.
command -v node >/dev/null && command -v npm >/dev/null || PACKAGES+=(nodejs npm)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# The independent MCAP reader (@mcap/core) and Foxglove's schemas for the
# export test, pinned by tools/npm/package-lock.json.
if [ ! -f tools/npm/node_modules/.package-lock.json ] || [ tools/npm/package-lock.json -nt tools/npm/node_modules/.package-lock.json ]; then
  echo "setup: npm ci in tools/npm/"
  (cd tools/npm && npm ci --no-audit --no-fund --loglevel=error)
fi

# The viewer's npm packages (three, uplot; playwright-core for its test),
# pinned by viewer/package-lock.json; the build copies them into build/viewer.
if [ ! -f viewer/node_modules/.package-lock.json ] || [ viewer/package-lock.json -nt viewer/node_modules/.package-lock.json ]; then
  echo "setup: npm ci in viewer/"
  (cd viewer && PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 npm ci --no-audit --no-fund --loglevel=error)
fi

BUILD_TYPE=${PERIMETER_BUILD_TYPE:-Release}
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE="$BUILD_TYPE" >/dev/null
cmake --build build --parallel "$(nproc)"
echo "setup: built build/perimeter"
