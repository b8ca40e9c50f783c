#!/usr/bin/env bash
# Every test: install dependencies, build the release preset, run the whole ctest suite.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
./scripts/build.sh release
ctest --preset release
