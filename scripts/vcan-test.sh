#!/usr/bin/env bash
# The socketcan backend on real Linux CAN. This machine's kernel has no AF_CAN, so this boots
# Debian's kernel (linux-image-amd64) under qemu-system-x86_64 with TCG (no KVM) from a small
# initramfs: busybox-static, the can, can-raw, can-dev, vcan and sch_tbf modules (and virtio_blk),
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

fail() { echo "vcan-test: $*" >&2; exit 1; }
command -v qemu-system-x86_64 >/dev/null || fail "qemu-system-x86_64 missing (package qemu-system-x86)"
command -v cpio >/dev/null || fail "cpio missing (package cpio)"
[[ -x /bin/busybox ]] && ! ldd /bin/busybox >/dev/null 2>&1 ||
  fail "no static /bin/busybox (package busybox-static)"
kernel=$(ls /boot/vmlinuz-* 2>/dev/null | sort -V | tail -1)
[[ -n $kernel ]] || fail "no kernel in /boot (package linux-image-amd64)"
version=${kernel#/boot/vmlinuz-}
modules=/lib/modules/$version/kernel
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
mkdir -p "$root"/{bin,sbin,usr/local/sbin,dev,proc,sys,tmp,modules,lib64}
cp /bin/busybox "$root/bin/busybox"

# Modules in load order (the .deb's modules.dep is not needed: the order is fixed here).
for module in net/can/can.ko net/can/can-raw.ko drivers/net/can/dev/can-dev.ko \
  drivers/net/can/vcan.ko net/sched/sch_tbf.ko drivers/virtio/virtio_ring.ko \
  drivers/virtio/virtio.ko drivers/virtio/virtio_pci_legacy_dev.ko \
  drivers/virtio/virtio_pci_modern_dev.ko drivers/virtio/virtio_pci.ko \
  drivers/block/virtio_blk.ko; do
  found=$(ls "$modules/$module"* 2>/dev/null | head -1)
  [[ -n $found ]] || fail "module $module missing from $modules"
  case $found in
    *.ko) cp "$found" "$root/modules/" ;;
    *.ko.xz) xz -dc "$found" >"$root/modules/$(basename "${found%.xz}")" ;;
    *.ko.zst) zstd -qdc "$found" >"$root/modules/$(basename "${found%.zst}")" ;;
    *) fail "unknown module format $found" ;;
  esac
done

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
# The boards' process reads one file (no includes): GuRoo's joint map with the boards' section.
# boards-feet.yaml adds the foot sensor boards of jointd-vcan-feet.yaml, reading the mock plant's
# feet: standing, GuRoo's weight (34.7 kg x 9.81 m/s², docs/guroo-model.md) on their eight cells.
python3 - config/hal/guroo.yaml tests/vcan/jointd-vcan-feet.yaml "$root/jointd" <<'PY'
import sys, yaml
hal = yaml.safe_load(open(sys.argv[1]))["hal"]
hal.pop("sim", None)
# Ten idle periods (faults.sh: 5 ms) before a board's watchdog trips: the emulated machine's
# exchanges come 10 ms apart one time in ten, 20 ms one in a hundred.
hal["can_sim"] = {"inner": "mock", "watchdog_ticks": 10}
yaml.safe_dump({"hal": hal}, open(f"{sys.argv[3]}/boards.yaml", "w"))
feet = yaml.safe_load(open(sys.argv[2]))["hal"]["socketcan"]["feet"]
hal["socketcan"] = {"feet": feet}
hal["mock"] = {"feet": [foot["name"] for foot in feet], "foot_cells": 4, "weight_n": 340.4}
yaml.safe_dump({"hal": hal}, open(f"{sys.argv[3]}/boards-feet.yaml", "w"))
PY
# The tests read GuRoo's joint map from the source tree, by the path they were built with (which
# may lie under /tmp: the initramfs root is writable, so no tmpfs is mounted over /tmp).
mkdir -p "$root$PWD/config/hal"
cp config/hal/guroo.yaml "$root$PWD/config/hal/"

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
for module in can can-raw can-dev vcan sch_tbf virtio_ring virtio virtio_pci_legacy_dev \
  virtio_pci_modern_dev virtio_pci virtio_blk; do
  insmod /modules/$module.ko || echo "VCAN-TEST: insmod $module failed"
done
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
(cd "$root" && find . | cpio -o -H newc --quiet | gzip -1) >"$work/initramfs.gz"
truncate -s 64M "$work/results.img"

echo "== qemu (TCG): $kernel, $(du -h "$work/initramfs.gz" | cut -f1) initramfs"
start=$(date +%s%N)
timeout "$timeout_s" qemu-system-x86_64 -accel tcg -m 1024 -smp 1 -nographic -no-reboot \
  -kernel "$kernel" -initrd "$work/initramfs.gz" \
  -drive "file=$work/results.img,format=raw,if=virtio" \
  -append "console=ttyS0 panic=-1 quiet loglevel=3" </dev/null | tee "$work/console.log" |
  grep -E '^(\[ |\[=|\[-|VCAN-|.*Failure|.*Expected|.*Actual|.*Which is)' || true
elapsed_ms=$((($(date +%s%N) - start) / 1000000))
echo "== qemu run: $((elapsed_ms / 1000)).$((elapsed_ms % 1000 / 100)) s"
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
