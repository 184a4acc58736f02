#!/usr/bin/env bash
# Sets up, builds and runs the whole test suite (unit, physics, end to end).
set -euo pipefail
cd "$(dirname "$0")/.."
deploy/setup.sh
deploy/build.sh
ctest --test-dir build --output-on-failure -j"$(nproc)" --timeout 900
