#!/usr/bin/env bash
# Set up (scripts/setup.sh), then build and test twice:
#   build/       RelWithDebInfo, warnings as errors, Pinocchio cross-checks
#   build-asan/  Debug with AddressSanitizer + UndefinedBehaviorSanitizer, warnings as errors, no Pinocchio
# Both configurations always run; the exit status is non-zero if anything failed.
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck source=setup.sh
source "$repo/scripts/setup.sh"
cd "$repo"

# configure_build_test <dir> <cmake -D args...>; returns non-zero on the first failing step.
# (Each step is checked explicitly: `set -e` does not apply inside a function called from `||`.)
configure_build_test() {
  local dir="$1"
  shift
  local cache="$repo/$dir/CMakeCache.txt"
  if [[ -f "$cache" ]] && ! grep -qx 'CMAKE_GENERATOR:INTERNAL=Ninja' "$cache"; then
    echo "test.sh: $dir/ was configured with another generator; remove it (rm -rf $dir) and re-run" >&2
    return 1
  fi
  echo "=== $dir: configure" >&2
  cmake -S "$repo" -B "$repo/$dir" -G Ninja -DUNIDYN_BUILD_TESTS=ON -DUNIDYN_BUILD_EXAMPLES=ON "$@" || return 1
  echo "=== $dir: build" >&2
  cmake --build "$repo/$dir" -j2 || return 1
  echo "=== $dir: test" >&2
  # two at a time: the tests share no files (the package tests order themselves by fixtures, the CLI tests write
  # into their own mkdtemp directories)
  ctest --test-dir "$repo/$dir" --output-on-failure -j2 || return 1
}

failed=()
# -g1 (line tables: enough for the sanitizers' and gdb's stack traces) rather than -g: full debug info of the
# Eigen-heavy test translation units costs about 15 % more compile time and a third more memory per compiler
configure_build_test build -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O2 -g1 -DNDEBUG" \
  -DUNIDYN_WERROR=ON -DUNIDYN_SANITIZE=OFF \
  "-DUNIDYN_PINOCCHIO_PREFIX=$UNIDYN_PINOCCHIO_PREFIX" "-DUNIDYN_PLOT_PYTHON=$UNIDYN_PLOT_PYTHON" || failed+=(build)

export ASAN_OPTIONS=detect_leaks=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# no examples under ASan (CI time: eight more Eigen-heavy builds; tests/test_sim.cpp covers the simulator there)
configure_build_test build-asan -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG=-g1 -DUNIDYN_SANITIZE=ON -DUNIDYN_WERROR=ON \
  -DUNIDYN_BUILD_EXAMPLES=OFF -DUNIDYN_PINOCCHIO_PREFIX= -DUNIDYN_PLOT_PYTHON= || failed+=(build-asan)

if ((${#failed[@]})); then
  echo "test.sh: FAILED: ${failed[*]}" >&2
  exit 1
fi
echo "test.sh: all passed (build, build-asan)" >&2
