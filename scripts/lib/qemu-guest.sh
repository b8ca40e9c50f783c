# shellcheck shell=bash disable=SC2154,SC2034  # root, work and the filter are the caller's; the module list is its
# The qemu guest with Linux CAN that scripts/vcan-test.sh and scripts/systemd-test.sh boot (sourced
# by both): Debian's kernel (linux-image-amd64) under qemu-system-x86_64 with TCG (no KVM, no
# AF_CAN needed on this machine) from a small initramfs whose /init is busybox-static's shell.
# Missing packages fail loudly. The caller sets `root` (the initramfs folder) and `work`.

guest_fail() { echo "${guest_name:-qemu-guest}: $*" >&2; exit 1; }

# Sets guest_kernel and guest_modules (the kernel's module tree), checks qemu, cpio and busybox.
guest_require() {
  command -v qemu-system-x86_64 >/dev/null || guest_fail "qemu-system-x86_64 missing (package qemu-system-x86)"
  command -v cpio >/dev/null || guest_fail "cpio missing (package cpio)"
  [[ -x /bin/busybox ]] && ! ldd /bin/busybox >/dev/null 2>&1 ||
    guest_fail "no static /bin/busybox (package busybox-static)"
  guest_kernel=$(ls /boot/vmlinuz-* 2>/dev/null | sort -V | tail -1)
  [[ -n $guest_kernel ]] || guest_fail "no kernel in /boot (package linux-image-amd64)"
  guest_modules=/lib/modules/${guest_kernel#/boot/vmlinuz-}/kernel
}

# The initramfs's busybox and, uncompressed in $root/modules, the kernel modules named (paths
# under the module tree, in load order: the .deb's modules.dep is not needed).
guest_root() {
  local module found
  mkdir -p "$root"/{bin,dev,proc,sys,tmp,modules}
  cp /bin/busybox "$root/bin/busybox"
  for module in "$@"; do
    found=$(ls "$guest_modules/$module"* 2>/dev/null | head -1)
    [[ -n $found ]] || guest_fail "module $module missing from $guest_modules"
    case $found in
      *.ko) cp "$found" "$root/modules/" ;;
      *.ko.xz) xz -dc "$found" >"$root/modules/$(basename "${found%.xz}")" ;;
      *.ko.zst) zstd -qdc "$found" >"$root/modules/$(basename "${found%.zst}")" ;;
      *) guest_fail "unknown module format $found" ;;
    esac
  done
}
# The modules both guests load: CAN with vcan, and virtio's PCI transport.
guest_can_modules="net/can/can.ko net/can/can-raw.ko drivers/net/can/dev/can-dev.ko
  drivers/net/can/vcan.ko drivers/virtio/virtio_ring.ko drivers/virtio/virtio.ko
  drivers/virtio/virtio_pci_legacy_dev.ko drivers/virtio/virtio_pci_modern_dev.ko
  drivers/virtio/virtio_pci.ko"
# The /init line that loads them all, in the order given to guest_root.
guest_insmod_line() {
  local module names=
  for module in "$@"; do names+=" $(basename "${module%.ko}")"; done
  echo "for module in$names; do insmod /modules/\$module.ko || echo \"GUEST: insmod \$module failed\"; done"
}

# The boards' process reads one file (no includes): GuRoo's joint map with the boards' section,
# $1/boards.yaml, its hal.urdf by this tree's absolute path (which the guest must hold); $1/boards-feet.yaml adds the foot sensor boards of jointd-vcan-feet.yaml, reading
# the mock plant's feet: standing, GuRoo's weight (34.7 kg x 9.81 m/s², docs/guroo-model.md) on
# their eight cells.
guest_boards_configs() {
  python3 - config/hal/guroo.yaml tests/vcan/jointd-vcan-feet.yaml "$1" <<'PY'
import os, sys, yaml
hal = yaml.safe_load(open(sys.argv[1]))["hal"]
hal.pop("sim", None)
hal["urdf"] = os.path.abspath(os.path.join(os.path.dirname(sys.argv[1]), hal["urdf"]))
# Ten idle periods (faults.sh: 5 ms) before a board's watchdog trips: the emulated machine's
# exchanges come 10 ms apart one time in ten, 20 ms one in a hundred.
hal["can_sim"] = {"inner": "mock", "watchdog_ticks": 10}
yaml.safe_dump({"hal": hal}, open(f"{sys.argv[3]}/boards.yaml", "w"))
feet = yaml.safe_load(open(sys.argv[2]))["hal"]["socketcan"]["feet"]
hal["socketcan"] = {"feet": feet}
hal["mock"] = {"feet": [foot["name"] for foot in feet], "foot_cells": 4, "weight_n": 340.4}
yaml.safe_dump({"hal": hal}, open(f"{sys.argv[3]}/boards-feet.yaml", "w"))
PY
}

# Packs $root as $work/initramfs.gz and boots it: guest_boot TIMEOUT_S APPEND [qemu option...].
# The serial console goes to $work/console.log, the lines matching $guest_console_filter to stdout;
# prints how long the guest ran.
guest_boot() {
  local timeout_s=$1 append=$2 start elapsed_ms
  shift 2
  (cd "$root" && find . | cpio -o -H newc --quiet | gzip -1) >"$work/initramfs.gz"
  echo "== qemu (TCG): $guest_kernel, $(du -h "$work/initramfs.gz" | cut -f1) initramfs"
  start=$(date +%s%N)
  timeout "$timeout_s" qemu-system-x86_64 -accel tcg -m 1024 -smp 1 -nographic -no-reboot \
    -kernel "$guest_kernel" -initrd "$work/initramfs.gz" "$@" \
    -append "console=ttyS0 panic=-1 quiet loglevel=3 $append" </dev/null | tee "$work/console.log" |
    grep -E "$guest_console_filter" || true
  elapsed_ms=$((($(date +%s%N) - start) / 1000000))
  echo "== qemu run: $((elapsed_ms / 1000)).$((elapsed_ms % 1000 / 100)) s"
}
