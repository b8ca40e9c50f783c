#!/usr/bin/env bash
# Checks the installed unit: systemd-analyze verify accepts it (pointing ExecStart at the built
# binary, since nothing is installed yet), and the properties real-time operation depends on are
# there — and RestrictRealtime, which would forbid SCHED_FIFO, is not.
set -euo pipefail
unit=$1
binary=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
sed -E "s#^ExecStart=[^ ]+#ExecStart=${binary}#" "$unit" > "$work/jointd.service"
systemd-analyze verify "$work/jointd.service"
for required in 'Type=notify' 'WatchdogSec=' 'LimitRTPRIO=' 'LimitMEMLOCK=infinity' \
                'RuntimeDirectory=jointd' 'StateDirectory=jointd' 'Restart=on-failure'; do
  grep -q "^${required}" "$work/jointd.service" || { echo "missing: $required"; exit 1; }
done
if grep -q '^RestrictRealtime' "$work/jointd.service"; then
  echo "RestrictRealtime would forbid SCHED_FIFO"; exit 1
fi
echo "jointd.service verified"
