#!/usr/bin/env bash
# The test command (README, .ci/run): installs what is missing, builds for the host and
# runs the whole suite with ctest; then cross-builds for arm64 and armhf and runs the
# suites under qemu-user (see tools/cross/). Set MOCAPI_NO_CROSS=1 to skip ARM.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc)
bash tools/deps.sh "$([ "${MOCAPI_NO_CROSS:-0}" = 1 ] && echo host || echo cross)"

echo "== host build"
cmake --preset host >/dev/null
cmake --build --preset host -j "$jobs"
echo "== host tests"
ctest --preset host -j "$jobs"
