#!/usr/bin/env bash
# The npm packages of the tests that drive jointd with real clients and readers (tests/live/*/):
# `npm ci` from each committed package-lock.json into that folder's node_modules. Idempotent.
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v npm >/dev/null; then
  echo "install-node-deps: no npm; apt-get install npm (Debian's nodejs comes without it)" >&2
  exit 1
fi
for manifest in tests/live/*/package.json; do
  [[ -e "$manifest" ]] || continue
  dir=$(dirname "$manifest")
  if [[ -e "$dir/package-lock.json" ]]; then
    (cd "$dir" && npm ci --no-audit --no-fund)
  else
    echo "$dir: no package-lock.json; run npm install there and commit the lock" >&2
    exit 1
  fi
done
