#!/usr/bin/env bash
# Developer tool (not CI): proves the README's two commands work on a fresh Debian 12.
# Resets a minimal bookworm root from a tarball, clones this repository's committed HEAD into it
# (work in progress never leaks in), runs ./scripts/test.sh and then ./scripts/run.sh inside it
# as root, and reports pass/fail with the wall-clock time of each top-level step.
#
# Usage (as root on a Debian host with debootstrap, git, tar):
#   scripts/check-fresh-debian.sh [--fresh-each] [test|run]...     (default: test run)
#     --fresh-each  reset the root before each command, not only once
# Environment:
#   JOINTD_FRESH_ROOT     the root's folder        (default: <repo>/../chroot-bookworm)
#   JOINTD_FRESH_TARBALL  its pristine tarball     (default: $JOINTD_FRESH_ROOT.tar; made by
#                         debootstrap --variant=minbase when absent)
#   JOINTD_FRESH_LOGS     full logs of each command (default: $JOINTD_FRESH_ROOT-logs)
#   JOINTD_FRESH_TIMEOUT  seconds per command      (default: 5400, CI's limit)
set -euo pipefail

repo=$(cd "$(dirname "$0")/.." && pwd)
root=${JOINTD_FRESH_ROOT:-$(dirname "$repo")/chroot-bookworm}
tarball=${JOINTD_FRESH_TARBALL:-$root.tar}
logs=${JOINTD_FRESH_LOGS:-$root-logs}
timeout_s=${JOINTD_FRESH_TIMEOUT:-5400}
mirror=http://deb.debian.org/debian

fresh_each=false
commands=()
for arg in "$@"; do
  case $arg in
    --fresh-each) fresh_each=true ;;
    test | run) commands+=("$arg") ;;
    *) echo "check-fresh-debian: unknown argument '$arg' (see the header of $0)" >&2; exit 2 ;;
  esac
done
((${#commands[@]})) || commands=(test run)

if [[ $(id -u) -ne 0 ]]; then
  echo "check-fresh-debian: needs root (debootstrap, chroot, mount)" >&2
  exit 1
fi
# rm -rf on the root must never reach the host or the repository.
case $root in
  /*) ;;
  *) echo "check-fresh-debian: JOINTD_FRESH_ROOT must be an absolute path" >&2; exit 1 ;;
esac
if [[ $root == / || $repo/ == "$root"/* || $root/ == "$repo"/* ]]; then
  echo "check-fresh-debian: root '$root' must lie outside the repository and not be /" >&2
  exit 1
fi

mounts_under_root() { awk -v r="$root" '$2 == r || index($2, r "/") == 1 {print $2}' /proc/mounts; }

unmount_root() {
  local target
  for target in dev sys proc; do
    if mountpoint -q "$root/$target"; then
      umount -R "$root/$target" 2>/dev/null || umount -R -l "$root/$target"
    fi
  done
}
running= # the timeout process of the command under way
# shellcheck disable=SC2317 # invoked by the trap
cleanup() {
  if [[ -n $running ]]; then
    kill -TERM "$running" 2>/dev/null || true # timeout passes it on to the command
    wait "$running" 2>/dev/null || true
  fi
  [[ ! -d $root/proc ]] || stop_leftovers interrupted
  unmount_root
}
trap cleanup EXIT
# Bash runs traps only between commands, so the command runs in the background and we wait on it.
trap 'exit 130' INT TERM HUP

mount_root() {
  mount -t proc proc "$root/proc"
  mount --rbind /sys "$root/sys" && mount --make-rslave "$root/sys"
  mount --rbind /dev "$root/dev" && mount --make-rslave "$root/dev"
}

make_tarball() {
  command -v debootstrap >/dev/null || { echo "check-fresh-debian: no $tarball and no debootstrap" >&2; exit 1; }
  echo "== debootstrap --variant=minbase bookworm (no $tarball yet)"
  rm -rf --one-file-system "$root"
  debootstrap --variant=minbase bookworm "$root" "$mirror" >"$logs/debootstrap.log" 2>&1 ||
    { tail -20 "$logs/debootstrap.log"; exit 1; }
  # The sources of a fresh Debian 12 install: release, updates, security.
  rm -f "$root/etc/apt/sources.list"
  cat >"$root/etc/apt/sources.list.d/debian.sources" <<EOF
Types: deb
URIs: $mirror
Suites: bookworm bookworm-updates
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg

Types: deb
URIs: http://deb.debian.org/debian-security
Suites: bookworm-security
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg
EOF
  chroot "$root" apt-get clean
  tar -C "$root" --numeric-owner -cpf "$tarball" .
}

reset_root() {
  unmount_root
  if [[ -n $(mounts_under_root) ]]; then
    echo "check-fresh-debian: still mounted under $root: $(mounts_under_root | tr '\n' ' ')" >&2
    exit 1
  fi
  [[ -f $tarball ]] || make_tarball
  rm -rf --one-file-system "$root"
  mkdir -p "$root"
  tar -C "$root" --numeric-owner -xpf "$tarball"
  cp -L /etc/resolv.conf "$root/etc/resolv.conf"
  git clone --quiet "$repo" "$root/root/jointd"
  checked_commit=$(git -C "$root/root/jointd" log -1 --format='%h %s')
  echo "== fresh root $root from $tarball, jointd at $checked_commit"
  mount_root
}

procs_in_root() {
  local proc
  for proc in /proc/[0-9]*; do
    [[ $(readlink "$proc/root" 2>/dev/null) == "$root" ]] && echo "${proc#/proc/}"
  done
  return 0
}

# A command that leaves processes behind would keep the mounts busy: name them and end them
# (they were started by this script, inside its own root).
stop_leftovers() {
  local pids
  pids=$(procs_in_root)
  [[ -n $pids ]] || return 0
  echo "-- $1: processes left running in the root; ending them:"
  # shellcheck disable=SC2086 # one argument per pid
  ps -o pid=,args= -p ${pids//$'\n'/,} | sed 's/^/   | /'
  # shellcheck disable=SC2086
  kill -TERM $pids 2>/dev/null || true
  sleep 5
  pids=$(procs_in_root)
  # shellcheck disable=SC2086
  [[ -z $pids ]] || kill -KILL $pids 2>/dev/null || true
}

# Prefixes each line with the wall-clock time it arrived.
stamp_lines() { while IFS= read -r line; do printf '%s %s\n' "$EPOCHREALTIME" "$line"; done; }

# Prints how long each traced top-level command of the script took (the time to the next one),
# when that is half a second or more.
step_times() {
  local trace=$1 end=$2
  awk -v end="$end" '
    function report(seconds) { if (seconds >= 0.5) printf "   %8.1f s  %s\n", seconds, cmd }
    { if (n) report($1 - start)
      start = $1; cmd = substr($0, length($1) + 2); n++ }
    END { if (n) report(end - start) }' "$trace"
}

format_duration() { printf '%dm%02ds' $(($1 / 60)) $(($1 % 60)); }

checked_commit=
declare -A outcome duration
run_in_root() {
  local name=$1 log=$logs/$1.log trace=$logs/$1.trace start end rc stamper
  echo "== ./scripts/$name.sh (log: $log)"
  exec 9> >(stamp_lines >"$trace")
  stamper=$!
  start=$EPOCHREALTIME
  set +e
  # The network's own trust: where the host reaches the registries through a proxy with a CA of
  # its own (NODE_EXTRA_CA_CERTS), a machine on that network has it too; npm in the root gets it.
  local network_ca=()
  if [[ -r ${NODE_EXTRA_CA_CERTS:-} ]]; then
    cp "$NODE_EXTRA_CA_CERTS" "$root/etc/network-extra-ca.crt"
    network_ca=(NODE_EXTRA_CA_CERTS=/etc/network-extra-ca.crt)
  fi
  # A root login's clean environment; bash -x on fd 9 names each top-level step for the timings.
  timeout --kill-after=30 "$timeout_s" chroot "$root" \
    /usr/bin/env -i HOME=/root TERM="${TERM:-dumb}" BASH_XTRACEFD=9 "${network_ca[@]}" \
    /bin/bash -lc "cd /root/jointd && exec bash -x ./scripts/$name.sh" >"$log" 2>&1 &
  running=$!
  wait "$running"
  rc=$?
  running=
  set -e
  end=$EPOCHREALTIME
  stop_leftovers "./scripts/$name.sh"
  exec 9>&-
  wait "$stamper" || true # so the trace is complete
  duration[$name]=$(awk -v a="$start" -v b="$end" 'BEGIN {printf "%d", b - a + 0.5}')
  if ((rc == 0)); then
    outcome[$name]=pass
  else
    outcome[$name]="FAIL (exit $rc)"
    ((rc != 124)) || outcome[$name]="FAIL (timed out after ${timeout_s} s)"
    echo "-- last lines of $log:"
    tail -40 "$log" | sed 's/^/   | /'
  fi
  echo "-- ./scripts/$name.sh: ${outcome[$name]} in $(format_duration "${duration[$name]}"); its steps:"
  step_times "$trace" "$end"
}

mkdir -p "$logs"
reset_root
for i in "${!commands[@]}"; do
  if $fresh_each && ((i > 0)); then reset_root; fi
  run_in_root "${commands[$i]}"
done
unmount_root

echo "== summary for $checked_commit"
status=0
for name in "${commands[@]}"; do
  echo "   ./scripts/$name.sh: ${outcome[$name]} in $(format_duration "${duration[$name]}")"
  [[ ${outcome[$name]} == pass ]] || status=1
done
exit $status
