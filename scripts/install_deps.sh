#!/usr/bin/env bash
# Installs every Debian (bookworm) package the project needs, then the few PyPI packages that
# Debian lacks (scripts/requirements-pypi.txt: pinned versions with their hashes) into the
# virtual environment .venv/ at the top of the repository (made with --system-site-packages, so
# it also sees the Debian packages). Idempotent: when everything is present it only runs
# `dpkg-query` and compares a stamp, and exits within a second.
#
# Usage: scripts/install_deps.sh        (as root, or with sudo available, for the Debian part)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

# The one list of the project's Debian packages.
PACKAGES=(
  # build
  build-essential cmake pkg-config ninja-build
  # bus: LCM 1.3.1 (C/C++ library, lcm-gen/lcm-logger/lcm-logplayer, Java for lcm-spy)
  liblcm-dev liblcm-bin liblcm-java libglib2.0-dev default-jdk-headless
  # authenticated bus (common/bus auth.h): Nettle's HMAC-SHA256
  nettle-dev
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
  # the Python tools' virtual environment (.venv, below) and what the MCAP reader needs
  python3-venv python3-pip python3-lz4 python3-zstandard
  # fuzzing (scripts/run_fuzz.sh): clang 14 and its libFuzzer/ASan runtimes
  clang libclang-rt-14-dev
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

# The PyPI part: .venv/ with exactly the pinned wheels (no dependency resolution: every
# dependency is either pinned in the file or a Debian package), checked by importing them.
install_venv() {
  local req="$root/scripts/requirements-pypi.txt" venv="$root/.venv"
  local stamp="$venv/.requirements.sha256" want
  want=$(sha256sum "$req" | cut -d' ' -f1)
  if [ -x "$venv/bin/python" ] && [ "$(cat "$stamp" 2>/dev/null)" = "$want" ]; then
    echo "install_deps: .venv up to date ($(grep -c '^[a-z]' "$req") PyPI packages)"
    return 0
  fi
  echo "install_deps: installing the PyPI packages of scripts/requirements-pypi.txt into .venv"
  /usr/bin/python3 -m venv --system-site-packages "$venv"
  "$venv/bin/python" -m pip install --quiet --disable-pip-version-check --no-deps \
    --only-binary=:all: --require-hashes -r "$req" ||
    { echo "install_deps: error: pip could not install $req into $venv (is PyPI reachable?)" >&2; exit 1; }
  # Each package imports with its dependencies (pip check would also judge Debian's own).
  "$venv/bin/python" -c "import lcm, mcap.reader, mcap_protobuf.decoder, foxglove, google.protobuf, numpy" ||
    { echo "install_deps: error: a package of $req does not import in $venv (see above)" >&2; exit 1; }
  echo "$want" > "$stamp"
}

if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#PACKAGES[@]} packages present"
  install_venv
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
install_venv
echo "install_deps: done"
