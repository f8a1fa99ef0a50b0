#!/usr/bin/env bash
# Builds the release preset and runs every test. The README's test command and CI both call this.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake --preset release -DRLS_WERROR="${RLS_WERROR:-OFF}"
cmake --build --preset release
ctest --preset release
