#!/usr/bin/env bash
# The test command: installs what is missing, builds, and runs the whole test suite (every ctest
# label: unit, cli, reproduction, ...). Extra arguments go to ctest, e.g. `-L unit`.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh
ctest --preset release -j "$(nproc)" "$@"
