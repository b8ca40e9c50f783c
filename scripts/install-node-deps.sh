#!/usr/bin/env bash
# The npm packages of the tests that drive jointd with real clients and readers: Foxglove's
# @foxglove/ws-protocol and ws (tests/live), the MCAP authors' @mcap/core (tests/live/mcap-reader),
# each pinned by its committed package-lock.json, `npm ci` into that folder's node_modules. A
# folder already installed from its very lock is left as it is.
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v npm >/dev/null; then
  echo "install-node-deps: no npm; apt-get install npm (Debian's nodejs comes without it)" >&2
  exit 1
fi
for manifest in tests/live/package.json tests/live/*/package.json; do
  [[ -e "$manifest" ]] || continue
  dir=$(dirname "$manifest")
  if [[ ! -e "$dir/package-lock.json" ]]; then
    echo "$dir: no package-lock.json; run npm install there and commit the lock" >&2
    exit 1
  fi
  stamp=$dir/node_modules/.installed-from-lock
  cmp -s "$dir/package-lock.json" "$stamp" && continue
  (cd "$dir" && npm ci --no-audit --no-fund)
  cp "$dir/package-lock.json" "$stamp"
done
