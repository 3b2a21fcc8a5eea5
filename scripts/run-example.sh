#!/usr/bin/env bash
# Build and run the dual-arm space robot example (build/examples/dual_arm_kinematics). No Pinocchio needed.
#   bash scripts/run-example.sh
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export UNIDYN_NO_PINOCCHIO=1
# shellcheck source=setup.sh
source "$repo/scripts/setup.sh"

cache="$repo/build/CMakeCache.txt"
if [[ -f "$cache" ]] && ! grep -qx 'CMAKE_GENERATOR:INTERNAL=Ninja' "$cache"; then
  echo "run-example.sh: build/ was configured with another generator; remove it (rm -rf build) and re-run" >&2
  exit 1
fi
cmake -S "$repo" -B "$repo/build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo
cmake --build "$repo/build" --target dual_arm_kinematics -j2
exec "$repo/build/examples/dual_arm_kinematics" "$@"
