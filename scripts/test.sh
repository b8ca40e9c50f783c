#!/usr/bin/env bash
# Every test: install dependencies (Debian's and the tests' npm packages), build the release
# preset, run the whole ctest suite, a jointd-tune study through a single-node Slurm, the vcan
# tests in qemu and the bounded fuzz runs.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
./scripts/build.sh release
./scripts/install-node-deps.sh  # the tests' npm clients and readers (tests/live)
ctest --preset release
# jointd-tune's cluster backend: munged, slurmctld, slurmd and PostgreSQL started here, a 2-task
# array study on each storage, one task cancelled mid-trial.
./scripts/slurm-test.sh build/release
./scripts/systemd-test.sh build/release  # the installed unit under systemd as PID 1 (a container, then the qemu guest on vcan0)
# Real Linux CAN in a qemu guest (this kernel has no AF_CAN), then the protocol's fuzz targets.
./scripts/vcan-test.sh build/release
FUZZ_SECONDS=30 ./scripts/fuzz.sh
