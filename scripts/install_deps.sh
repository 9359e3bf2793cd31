#!/usr/bin/env bash
# Installs every Debian (bookworm) package the project needs. Idempotent: when every
# package is present it only runs `dpkg-query` and exits within a second.
#
# Usage: scripts/install_deps.sh        (as root, or with sudo available)
set -euo pipefail

# The one list of the project's Debian packages.
PACKAGES=(
  # build
  build-essential cmake pkg-config ninja-build
  # bus: LCM 1.3.1 (C/C++ library, lcm-gen/lcm-logger/lcm-logplayer, Java for lcm-spy)
  liblcm-dev liblcm-bin liblcm-java libglib2.0-dev default-jdk-headless
  # math, physics, world
  libeigen3-dev libbullet-dev liboctomap-dev libdynamicedt3d-dev
  # config, tests
  libyaml-cpp-dev libgtest-dev
  # rendering and plots
  libopencv-dev libavformat-dev libavcodec-dev libavutil-dev libosmesa6-dev libglu1-mesa-dev python3 python3-matplotlib python3-numpy
  # scripts: multicast route, network namespaces (run_netns.sh), JSON checks
  iproute2 python3-yaml
  # campaigns (tools/uvms_campaign): Dask distributed 2022.12 (the `dask scheduler` / `dask worker`
  # commands), the progress bar
  python3-dask python3-distributed python3-tqdm
  # fuzzing (scripts/run_fuzz.sh): clang 14 and its libFuzzer/ASan runtimes
  clang libclang-rt-14-dev
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi

echo "install_deps: installing ${#missing[@]} missing packages: ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then SUDO="sudo"; else
    echo "install_deps: error: not root and no sudo; install as root: apt-get install ${missing[*]}" >&2
    exit 1
  fi
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "install_deps: done"
