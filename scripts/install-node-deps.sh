#!/usr/bin/env bash
# The live view's test client: Foxglove's @foxglove/ws-protocol and ws, pinned by
# tests/live/package-lock.json, into tests/live/node_modules. Does nothing when they were
# installed from this very lock already.
set -euo pipefail
cd "$(dirname "$0")/../tests/live"
stamp=node_modules/.installed-from-lock
if cmp -s package-lock.json "$stamp"; then
  exit 0
fi
npm ci --no-audit --no-fund
cp package-lock.json "$stamp"
