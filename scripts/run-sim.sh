#!/usr/bin/env bash
# The main job: set up (scripts/setup.sh: the Debian packages, and the venv whose matplotlib draws the plot), build
# the `unidyn` tool and run its default simulation: the 2-arm space robot on a free-floating base carrying a 20 kg
# object along a smooth path with a computed-torque controller for 10 s. Leaves the summary on stdout and the
# trajectory and the plot in out/ (sim.csv, sim.png).
#   bash scripts/run-sim.sh [unidyn sim options...]     e.g. --scenario flexible-base, --method bdf, --rtol 1e-10
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck source=setup.sh
source "$repo/scripts/setup.sh"

cache="$repo/build/CMakeCache.txt"
if [[ -f "$cache" ]] && ! grep -qx 'CMAKE_GENERATOR:INTERNAL=Ninja' "$cache"; then
  echo "run-sim.sh: build/ was configured with another generator; remove it (rm -rf build) and re-run" >&2
  exit 1
fi
cmake -S "$repo" -B "$repo/build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build "$repo/build" --target unidyn_cli -j2
mkdir -p "$repo/out"
export UNIDYN_PLOT_PYTHON
exec "$repo/build/src/unidyn" sim --csv "$repo/out/sim.csv" --plot "$repo/out/sim.png" "$@"
