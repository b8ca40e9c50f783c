#!/usr/bin/env bash
# Checks the installed unit: systemd-analyze verify accepts it (pointing ExecStart and
# ExecStopPost at the built binaries, since nothing is installed yet); the properties real-time
# operation depends on are there — and RestrictRealtime, which would forbid SCHED_FIFO, is not;
# ExecStopPost disarms; `systemd-analyze security` rates its exposure at most 3.0.
#   verify_unit.sh UNIT JOINTD JOINTD_DISARM
set -euo pipefail
unit=$1
binary=$2
disarm=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
sed -E -e "s#^ExecStart=[^ ]+#ExecStart=${binary}#" -e "s#^ExecStopPost=[^ ]+#ExecStopPost=${disarm}#" \
  "$unit" >"$work/jointd.service"
systemd-analyze verify "$work/jointd.service"
for required in 'Type=notify' 'WatchdogSec=' 'LimitRTPRIO=' 'LimitMEMLOCK=infinity' \
  'RuntimeDirectory=jointd' 'StateDirectory=jointd' 'Restart=on-failure' \
  'ExecStopPost=.*jointd-disarm --config' 'RestrictAddressFamilies=.*AF_CAN' \
  'RestrictAddressFamilies=.*AF_UNIX'; do
  grep -q "^${required}" "$work/jointd.service" || { echo "missing: $required"; exit 1; }
done
if grep -q '^RestrictRealtime' "$work/jointd.service"; then
  echo "RestrictRealtime would forbid SCHED_FIFO"; exit 1
fi
# ExecStart and ExecStopPost read the same config.
start_config=$(sed -nE 's#^ExecStart=.* --config ([^ ]+).*#\1#p' "$unit")
stop_config=$(sed -nE 's#^ExecStopPost=.* --config ([^ ]+).*#\1#p' "$unit")
[[ -n $start_config && $start_config == "$stop_config" ]] ||
  { echo "ExecStopPost disarms '$stop_config', ExecStart runs '$start_config'"; exit 1; }

report=$(systemd-analyze security --offline=true --no-pager "$work/jointd.service" 2>&1)
exposure=$(sed -nE 's/.*Overall exposure level for [^:]+: ([0-9.]+).*/\1/p' <<<"$report")
[[ -n $exposure ]] || { echo "$report"; echo "no overall exposure in the report"; exit 1; }
if ! awk -v e="$exposure" 'BEGIN { exit !(e <= 3.0) }'; then
  grep '✗' <<<"$report"
  echo "systemd-analyze security: exposure $exposure, more than 3.0"
  exit 1
fi
echo "jointd.service verified; systemd-analyze security exposure $exposure"
