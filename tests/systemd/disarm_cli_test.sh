#!/usr/bin/env bash
# jointd-disarm, the unit's ExecStopPost, as systemd runs it: a config without a CAN bus has
# nothing to disarm (exit 0), a socketcan config whose interface cannot be opened fails naming it
# (exit 1; this machine's kernel has no AF_CAN at all: the frames themselves are tested in the
# qemu guest's kill9 scenario), a config that does not load fails with its file (exit 2).
#   disarm_cli_test.sh JOINTD_DISARM CONFIG_DIR
set -uo pipefail
disarm=$1
config_dir=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "disarm_cli_test: $*"; exit 1; }

out=$("$disarm" --config "$config_dir/jointd.yaml" 2>&1)
(($? == 0)) || fail "the simulation's config: $out"
grep -q "nothing to disarm" <<<"$out" || fail "the simulation's config: $out"

printf 'include: %s/hal/guroo.yaml\nhal:\n  backend: socketcan\n  socketcan: {interface: nocan9}\n' \
  "$config_dir" >"$work/robot.yaml"
out=$("$disarm" --config "$work/robot.yaml" 2>&1)
(($? == 1)) || fail "an interface that cannot be opened: exit not 1: $out"
grep -q "cannot open the CAN bus nocan9" <<<"$out" || fail "the interface is not named: $out"

printf 'hal: {backend: socketcan, boards: x}\n' >"$work/broken.yaml"
out=$("$disarm" --config "$work/broken.yaml" 2>&1)
(($? == 2)) || fail "a broken config: exit not 2: $out"
grep -q "broken.yaml" <<<"$out" || fail "a broken config is not named: $out"
echo "jointd-disarm: exit codes and messages as expected"
