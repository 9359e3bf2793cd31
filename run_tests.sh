#!/usr/bin/env bash
# The project's test command: installs what is missing, sets up multicast on loopback,
# configures and builds in build/, runs ctest. Its exit code is the tests' verdict.
#
# Usage: ./run_tests.sh [ctest arguments...]     e.g. ./run_tests.sh -L math
# Environment: JOBS (build parallelism, default: number of cores).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")"
t0=$(date +%s)
./scripts/install_deps.sh
./scripts/setup_multicast.sh --test-group 239.255.76.67
jobs="${JOBS:-$(nproc)}"
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build -j "$jobs"
echo "run_tests: build done in $(( $(date +%s) - t0 )) s"
set +e
(cd build && ctest --output-on-failure -j "$jobs" "$@")
rc=$?
set -e
echo "run_tests: finished in $(( $(date +%s) - t0 )) s, ctest exit code $rc"
exit $rc
