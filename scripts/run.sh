#!/usr/bin/env bash
# The main job: install dependencies, build, install jointd, and run the simulated crouch of the
# paper through the installed daemon with its installed config — 18 cycles of 8 s in lockstep —
# printing the per-joint RMS table. The report lands in results/main/.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
./scripts/build.sh release
cmake --install build/release > /dev/null
prefix=$(sed -n 's/^CMAKE_INSTALL_PREFIX:PATH=//p' build/release/CMakeCache.txt)
mkdir -p results/main
echo "== jointd installed under ${prefix}; running the crouch (2 s settle + 18 cycles of 8 s)"
"${prefix}/bin/jointd" --config "${prefix}/etc/jointd/jointd.yaml" --lockstep --duration 146 \
  --report results/main/report.json --telemetry results/main/telemetry.csv
echo "== report: results/main/report.json, telemetry: results/main/telemetry.csv"
