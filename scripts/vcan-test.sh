#!/usr/bin/env bash
# The socketcan backend on real Linux CAN. This machine's kernel has no AF_CAN, so this boots
# Debian's kernel (linux-image-amd64) under qemu-system-x86_64 with TCG (no KVM) from a small
# initramfs (scripts/lib/qemu-guest.sh, shared with scripts/systemd-test.sh's guest): busybox-static, the can, can-raw, can-dev, vcan and sch_tbf modules (and virtio_blk),
# iproute2's ip and tc, can-utils' candump, cansend and cangen, and the build's binaries with their
# shared libraries. The guest creates vcan0 and runs
#   - tests/vcan's vcan_test against the can_board_sim process there;
#   - tests/vcan/faults.sh: the real jointd (socketcan backend, the crouch, its plugins and config)
#     against can_board_sim, one fault scenario after another, candump -L recording the bus;
# then writes the candump logs as a tar onto a second virtio disk (the serial console is slow),
# which this script unpacks into $VCAN_RESULTS (default: <build dir>/vcan-results) and judges
# with tests/vcan/judge_candump.py: what the boards were commanded and when.
# Missing packages or binaries fail loudly; nothing is skipped.
#   Usage: scripts/vcan-test.sh [build dir]      (default: build/release)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/release}
timeout_s=${VCAN_TEST_TIMEOUT:-900}
results=${VCAN_RESULTS:-$build/vcan-results}

source scripts/lib/qemu-guest.sh
guest_name=vcan-test
fail() { guest_fail "$@"; }
guest_require
for tool in candump cansend cangen; do
  command -v $tool >/dev/null || fail "$tool missing (package can-utils)"
done
python3 -c 'import yaml' 2>/dev/null || fail "python3 with yaml missing (package python3-yaml)"
for binary in "$build/tests/vcan/vcan_test" "$build/hal/can_board_sim/can_board_sim" \
  "$build/daemon/jointd" "$build/hal/socketcan/jointd-disarm" "$build/daemon/jointctl/jointctl" \
  "$build/plugins/jointd_pi.so" \
  "$build/plugins/jointd_fam.so"; do
  [[ -e $binary ]] || fail "$binary not built (scripts/build.sh first)"
done

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
root=$work/root
modules="$guest_can_modules net/sched/sch_tbf.ko drivers/block/virtio_blk.ko"
# shellcheck disable=SC2086
guest_root $modules
mkdir -p "$root"/{sbin,usr/local/sbin,lib64}

# Dynamic binaries with the libraries they load, at the same paths.
copy_with_libraries() {
  local binary=$1 target=$2 library
  cp "$binary" "$root/$target"
  for library in $(ldd "$binary" | grep -o '/[^ ]*'); do
    mkdir -p "$root$(dirname "$library")"
    cp -L "$library" "$root$library"
  done
}
copy_with_libraries "$build/tests/vcan/vcan_test" bin/vcan_test
copy_with_libraries "$build/hal/can_board_sim/can_board_sim" bin/can_board_sim
# iproute2's, by absolute path: busybox's shell prefers its own applets (and its tc knows no tbf).
copy_with_libraries "$(command -v ip)" usr/local/sbin/ip
copy_with_libraries "$(command -v tc)" usr/local/sbin/tc
for tool in candump cansend cangen; do copy_with_libraries "$(command -v $tool)" bin/$tool; done
copy_with_libraries "$(command -v chrt)" bin/chrt  # util-linux's: busybox has none
# jointd as installed under /jointd, the source tree's config and tests/vcan beside it, so the
# config's relative includes resolve as they do here; plugins next to bin/ (default_plugin_dirs).
mkdir -p "$root/jointd/bin" "$root/jointd/plugins" "$root/jointd/tests/vcan"
copy_with_libraries "$build/daemon/jointd" jointd/bin/jointd
copy_with_libraries "$build/hal/socketcan/jointd-disarm" jointd/bin/jointd-disarm
copy_with_libraries "$build/daemon/jointctl/jointctl" jointd/bin/jointctl
copy_with_libraries "$build/hal/can_board_sim/can_board_sim" jointd/bin/can_board_sim
for plugin in "$build"/plugins/jointd_*.so; do
  copy_with_libraries "$plugin" "jointd/plugins/$(basename "$plugin")"
done
cp -r config "$root/jointd/config"
cp tests/vcan/jointd-vcan*.yaml tests/vcan/faults.sh "$root/jointd/tests/vcan/"
guest_boards_configs "$root/jointd"
# The tests read GuRoo's joint map and its URDF from the source tree, by the path they were built
# with (which may lie under /tmp: the initramfs root is writable, so no tmpfs is mounted over
# /tmp); the boards' configs name that URDF by the same path.
mkdir -p "$root$PWD/config/hal"
cp config/hal/guroo.yaml "$root$PWD/config/hal/"
cp config/guroo.urdf "$root$PWD/config/"

# VCAN_SCENARIOS and VCAN_GTEST_FILTER narrow a run down while working on one part.
{
  echo '#!/bin/busybox sh'
  echo "VCAN_SCENARIOS='${VCAN_SCENARIOS:-}' VCAN_GTEST_FILTER='${VCAN_GTEST_FILTER:-*}'"
} >"$root/init"
cat >>"$root/init" <<'INIT'
/bin/busybox --install -s /bin
export PATH=/sbin:/bin
mount -t proc proc /proc
mount -t sysfs sysfs /sys
mount -t devtmpfs devtmpfs /dev
INIT
# shellcheck disable=SC2086
guest_insmod_line $modules >>"$root/init"
cat >>"$root/init" <<'INIT'
ip link add dev vcan0 type vcan && ip link set vcan0 up
echo "VCAN-TEST: guest up, $(cat /proc/uptime | cut -d' ' -f1) s after boot"
JOINTD_CAN_INTERFACE=vcan0 JOINTD_CAN_BOARD_SIM=/bin/can_board_sim JOINTD_TC=/usr/local/sbin/tc \
  /bin/vcan_test --gtest_color=no "--gtest_filter=$VCAN_GTEST_FILTER"
echo "VCAN-TEST-EXIT: $?"
mkdir -p /results
/jointd/tests/vcan/faults.sh /results $VCAN_SCENARIOS
[ -b /dev/vda ] && tar -cf /dev/vda -C /results . && sync && echo "VCAN-RESULTS: written"
poweroff -f
INIT
chmod +x "$root/init"
truncate -s 64M "$work/results.img"
guest_console_filter='^(\[ |\[=|\[-|VCAN-|GUEST:|.*Failure|.*Expected|.*Actual|.*Which is)'
guest_boot "$timeout_s" "" -drive "file=$work/results.img,format=raw,if=virtio"
grep -q '^VCAN-RESULTS: written' "$work/console.log" || {
  tail -40 "$work/console.log" >&2
  fail "the guest wrote no results (or never got to run the tests)"
}
rm -rf "$results" && mkdir -p "$results"
tar -xf "$work/results.img" -C "$results"
echo "== the fault scenarios, judged from candump ($results)"
judged=0
python3 tests/vcan/judge_candump.py "$results" tests/vcan/jointd-vcan.yaml ${VCAN_SCENARIOS:-} ||
  judged=$?
grep -q '^VCAN-TEST-EXIT: 0' "$work/console.log" ||
  fail "the tests in the guest failed"
((judged == 0)) || fail "a fault scenario failed (logs in $results)"
echo "vcan-test: passed"
