#!/usr/bin/env bash
# The newcomer's demo: set-up and build (as ./run_tests.sh does, without the tests), then the
# paper's scenario into out/paper_4uvms/, ending with where the results are.
#
# Usage: ./run_demo.sh [run_scenario.sh options, e.g. --no-video --duration 60]
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")"
./scripts/install_deps.sh
./scripts/setup_multicast.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build -j "${JOBS:-$(nproc)}"
./scripts/run_scenario.sh config/scenarios/paper_4uvms.yaml --out out/paper_4uvms "$@"
echo
echo "Results in out/paper_4uvms/:"
for f in summary.json video.mp4 plots csv run.lcm logs world.bt; do
  [ -e "out/paper_4uvms/$f" ] && echo "  out/paper_4uvms/$f"
done
echo "Replay: lcm-logplayer --lcm-url=\$(cat out/paper_4uvms/lcm_url.txt) out/paper_4uvms/run.lcm"
