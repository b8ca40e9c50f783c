#!/usr/bin/env bash
# Wake-up latency of jointd's real-time loop beside cyclictest (rt-tests) at the same period
# (4 ms), SCHED_FIFO priority (80) and duration, run one after the other on this machine.
# Usage: scripts/latency-bench.sh [seconds]   (default 60). Prints both and their ratios.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
[[ -x build/release/daemon/jointd ]] || ./scripts/build.sh release

echo "== jointd: ${seconds} s real time, 21 joints (mock backend), priority 80"
build/release/daemon/jointd --config bench/daemon/guroo_mock.yaml --duration "$seconds" \
  --report "$work/jointd.json" --log-level warn > /dev/null
echo "== cyclictest: ${seconds} s, 4000 us interval, priority 80"
cyclictest --mlockall --priority=80 --interval=4000 --duration="${seconds}s" --histogram=20000 \
  --quiet > "$work/cyclictest.txt"

python3 - "$work/jointd.json" "$work/cyclictest.txt" "$(nproc)" <<'PY'
import json, sys
report = json.load(open(sys.argv[1]))
lat = report["latency_us"]
counts = {}
for line in open(sys.argv[2]):
    if line.startswith("#") or not line.strip():
        continue
    fields = line.split()
    counts[int(fields[0])] = sum(int(f) for f in fields[1:])
total = sum(counts.values())
def percentile(p):
    seen = 0
    for us in sorted(counts):
        seen += counts[us]
        if seen >= p * total:
            return float(us)
    return float(max(counts))
ct = {"p50": percentile(0.5), "p99": percentile(0.99), "max": float(max(u for u, c in counts.items() if c))}
print(f"{'':10}{'samples':>10}{'p50 us':>10}{'p99 us':>10}{'max us':>10}")
print(f"{'jointd':10}{lat['samples']:>10.0f}{lat['p50']:>10.0f}{lat['p99']:>10.0f}{lat['max']:>10.0f}")
print(f"{'cyclictest':10}{total:>10}{ct['p50']:>10.0f}{ct['p99']:>10.0f}{ct['max']:>10.0f}")
for k in ("p50", "p99", "max"):
    ratio = lat[k] / ct[k] if ct[k] > 0 else float("nan")
    print(f"ratio jointd/cyclictest {k}: {ratio:.2f}")
print(f"jointd overruns: {report['overruns']}, missed periods: {report['missed_periods']}; "
      f"machine: {sys.argv[3]} cores")
PY
