#!/usr/bin/env bash
# jointd-generator: a socketcan config binds the unit to its interface's device (the name
# escaped as systemd spells it); a config without CAN, or none at all, gets no drop-in.
#   generator_test.sh GENERATOR JOINTD_DISARM CONFIG_DIR
set -euo pipefail
generator=$1
export JOINTD_DISARM=$2
config_dir=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "generator_test: $*"; exit 1; }

robot() {
  printf 'include: %s/hal/guroo.yaml\nhal:\n  backend: socketcan\n  socketcan: {interface: %s}\n' \
    "$config_dir" "$1" >"$work/robot.yaml"
  rm -rf "$work/out"
  JOINTD_CONFIG=$work/robot.yaml "$generator" "$work/out" "$work/early" "$work/late"
  cat "$work/out/jointd.service.d/can-interface.conf"
}

dropin=$(robot can0)
grep -qx 'BindsTo=sys-subsystem-net-devices-can0.device' <<<"$dropin" || fail "no BindsTo: $dropin"
grep -qx 'After=sys-subsystem-net-devices-can0.device' <<<"$dropin" || fail "no After: $dropin"
dropin=$(robot can-left)
grep -qxF 'BindsTo=sys-subsystem-net-devices-can\x2dleft.device' <<<"$dropin" ||
  fail "the interface name is not escaped: $dropin"

rm -rf "$work/out"
JOINTD_CONFIG=$config_dir/jointd.yaml "$generator" "$work/out" "$work/early" "$work/late"
[[ ! -e $work/out/jointd.service.d ]] || fail "the simulation's config got a drop-in"
JOINTD_CONFIG=$work/missing.yaml "$generator" "$work/out" "$work/early" "$work/late"
[[ ! -e $work/out/jointd.service.d ]] || fail "a missing config got a drop-in"
echo "jointd-generator: drop-ins as expected"
