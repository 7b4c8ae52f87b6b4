#!/usr/bin/env bash
# Installs what is missing, builds, and runs one simulated search on the one-wall area with
# the shipped model:
# the map, the detector's path and the source estimate.
set -euo pipefail
cd "$(dirname "$0")/.."
deploy/install-deps.sh
deploy/build.sh
BUILD_DIR=${RADSEARCH_BUILD_DIR:-build}
LAB="$BUILD_DIR/models/tools/radsearch-lab"
echo
echo "== One simulated search on the one-wall area with the shipped model (source behind the wall, 1000 cps)"
"$LAB" simulate --layout one-wall --start 0,0 --source 8.2,2.4 --intensity 1000 --policy dqn --seed 7
echo
echo "== The same area, 100 searches per navigator (the same sources for each)"
for p in dqn bayes gradient oracle; do
  "$LAB" evaluate --layout one-wall --start 0,0 --intensity 1000 --episodes 100 --policy "$p" --seed 1
done
echo
echo "Next: $LAB --help"
