#!/usr/bin/env bash
# The main job: install dependencies, build, install jointd, and run it.
# Until the daemon lands this runs the controller benchmarks.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
./scripts/build.sh release
cmake --install build/release >/dev/null
echo "== jointd installed under $(grep CMAKE_INSTALL_PREFIX: build/release/CMakeCache.txt | cut -d= -f2)"
for bench in build/release/bench/*/*_bench; do
  echo "== $bench"
  "$bench" --benchmark_min_time=0.2
done
