#!/usr/bin/env bash
# Installs everything jointd needs to build, test and benchmark, from Debian 12 packages only.
# Idempotent: when every package is already installed it does nothing (no network needed).
set -euo pipefail

packages=(
  # toolchain
  g++ cmake ninja-build pkg-config make clang
  # libraries of the design card and their peers
  libsimbody-dev liburdfdom-dev liburdfdom-tools libtinyxml-dev libyaml-cpp-dev libboost-dev libfmt-dev
  libspdlog-dev libcli11-dev nlohmann-json3-dev libsystemd-dev
  # Boost.Math's periodic interpolant of the motion files (daemon/motion/) needs FFTW
  libfftw3-dev
  # GSL's periodic cubic spline through the motion files' time-stamped keyframes (daemon/motion/)
  libgsl-dev
  # the live view's link poses (daemon/kinematics/); it brings libeigen3-dev
  liborocos-kdl-dev
  # the sizes of functions (tests/architecture/check_sizes.py: readability-function-size)
  clang-tidy-14
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev libfuzzylite-dev libmujoco-dev libqhull-dev
  # the CAN tests: a qemu guest with Debian's kernel (vcan) and busybox; clang's libFuzzer
  qemu-system-x86 linux-image-amd64 busybox-static cpio iproute2 libclang-rt-14-dev
  # the guest's bus tools (candump, cansend, cangen) and chrt for the boards' priority there
  can-utils util-linux
  # the daemon's unit check, plots; socat for the control socket's examples (docs/control-socket.md)
  systemd python3 python3-matplotlib socat
  # the unit under a real PID 1 (scripts/systemd-test.sh) and its system-call audit
  systemd-container strace
  # `jointctl watch` on a real terminal (tests/control/control_socket_jointctl_test.cpp)
  tmux
  # benchmark peers: cyclictest for the wake-up latency comparison
  rt-tests
  # jointd-tune (tools/tune/): Optuna studies, their specs, fANOVA importance; a single-node Slurm
  # for its cluster test (scripts/slurm-test.sh); PostgreSQL, a study storage, and its driver
  python3-optuna python3-yaml python3-sklearn slurm-wlm munge postgresql python3-psycopg2
  # Node for the tests with the format's and protocol's own clients (scripts/install-node-deps.sh)
  nodejs
)

missing=()
for pkg in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$pkg")
  fi
done
# Debian's nodejs needs Debian's npm beside it; a NodeSource nodejs brings its own (and Debian's
# npm would not install beside it), so npm is asked for only where none is on the PATH.
command -v npm >/dev/null || missing+=(npm)
if ((${#missing[@]} == 0)); then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

if [[ $(id -u) -ne 0 ]]; then
  echo "install-deps: missing packages (${missing[*]}); run as root or install them" >&2
  exit 1
fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get -o DPkg::Lock::Timeout=600 update -q
apt-get -o DPkg::Lock::Timeout=600 install -y -q --no-install-recommends "${missing[@]}"
