#!/usr/bin/env bash
# Every test: install dependencies, build the release preset, run the whole ctest suite, the
# vcan tests in qemu and the bounded fuzz runs.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
./scripts/build.sh release
ctest --preset release
# Real Linux CAN in a qemu guest (this kernel has no AF_CAN), then the protocol's fuzz targets.
./scripts/vcan-test.sh build/release
FUZZ_SECONDS=30 ./scripts/fuzz.sh
