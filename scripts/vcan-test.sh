#!/usr/bin/env bash
# The socketcan backend on real Linux CAN. This machine's kernel has no AF_CAN, so this boots
# Debian's kernel (linux-image-amd64) under qemu-system-x86_64 with TCG (no KVM) from a small
# initramfs: busybox-static, the can, can-raw, can-dev, vcan and sch_tbf modules, iproute2's ip
# and tc, and the test binaries of the build with their shared libraries. The guest creates vcan0
# and runs tests/vcan's vcan_test against the can_board_sim process there.
# Missing packages or binaries fail loudly; nothing is skipped.
#   Usage: scripts/vcan-test.sh [build dir]      (default: build/release)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/release}
timeout_s=${VCAN_TEST_TIMEOUT:-600}

fail() { echo "vcan-test: $*" >&2; exit 1; }
command -v qemu-system-x86_64 >/dev/null || fail "qemu-system-x86_64 missing (package qemu-system-x86)"
command -v cpio >/dev/null || fail "cpio missing (package cpio)"
[[ -x /bin/busybox ]] && ! ldd /bin/busybox >/dev/null 2>&1 ||
  fail "no static /bin/busybox (package busybox-static)"
kernel=$(ls /boot/vmlinuz-* 2>/dev/null | sort -V | tail -1)
[[ -n $kernel ]] || fail "no kernel in /boot (package linux-image-amd64)"
version=${kernel#/boot/vmlinuz-}
modules=/lib/modules/$version/kernel
for binary in "$build/tests/vcan/vcan_test" "$build/hal/can_board_sim/can_board_sim"; do
  [[ -x $binary ]] || fail "$binary not built (scripts/build.sh first)"
done

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
root=$work/root
mkdir -p "$root"/{bin,sbin,usr/local/sbin,dev,proc,sys,tmp,modules,lib64}
cp /bin/busybox "$root/bin/busybox"

# Modules in load order (the .deb's modules.dep is not needed: the order is fixed here).
for module in net/can/can.ko net/can/can-raw.ko drivers/net/can/dev/can-dev.ko \
  drivers/net/can/vcan.ko net/sched/sch_tbf.ko; do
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
# The tests read GuRoo's joint map from the source tree, by the path they were built with (which
# may lie under /tmp: the initramfs root is writable, so no tmpfs is mounted over /tmp).
mkdir -p "$root$PWD/config/hal"
cp config/hal/guroo.yaml "$root$PWD/config/hal/"

cat >"$root/init" <<'INIT'
#!/bin/busybox sh
/bin/busybox --install -s /bin
export PATH=/sbin:/bin
mount -t proc proc /proc
mount -t sysfs sysfs /sys
mount -t devtmpfs devtmpfs /dev
for module in can can-raw can-dev vcan sch_tbf; do
  insmod /modules/$module.ko || echo "VCAN-TEST: insmod $module failed"
done
ip link add dev vcan0 type vcan && ip link set vcan0 up
echo "VCAN-TEST: guest up, $(cat /proc/uptime | cut -d' ' -f1) s after boot"
JOINTD_CAN_INTERFACE=vcan0 JOINTD_CAN_BOARD_SIM=/bin/can_board_sim JOINTD_TC=/usr/local/sbin/tc \
  /bin/vcan_test --gtest_color=no
echo "VCAN-TEST-EXIT: $?"
poweroff -f
INIT
chmod +x "$root/init"
(cd "$root" && find . | cpio -o -H newc --quiet | gzip -1) >"$work/initramfs.gz"

echo "== qemu (TCG): $kernel, $(du -h "$work/initramfs.gz" | cut -f1) initramfs"
start=$(date +%s%N)
timeout "$timeout_s" qemu-system-x86_64 -accel tcg -m 512 -smp 1 -nographic -no-reboot \
  -kernel "$kernel" -initrd "$work/initramfs.gz" \
  -append "console=ttyS0 panic=-1 quiet loglevel=3" </dev/null | tee "$work/console.log" |
  grep -E '^(\[ |\[=|\[-|VCAN-TEST|.*Failure|.*Expected|.*Actual|.*Which is)' || true
elapsed_ms=$((($(date +%s%N) - start) / 1000000))
echo "== qemu run: $((elapsed_ms / 1000)).$((elapsed_ms % 1000 / 100)) s"
grep -q '^VCAN-TEST-EXIT: 0' "$work/console.log" || {
  tail -40 "$work/console.log" >&2
  fail "the tests in the guest failed (or it never got to run them)"
}
echo "vcan-test: passed"
