#!/usr/bin/env bash
# Fuzz the URDF loader: scripts/fuzz-urdf.sh [SECONDS] (default 60).
# Configures and builds tests/fuzz/fuzz_urdf with clang + libFuzzer + ASan + UBSan in build-fuzz/ (its own
# configure, independent of build/ and build-asan/), then runs it single-process for SECONDS on a working copy
# of the seed corpus (build-fuzz/corpus/; the repo's tests/fuzz/corpus/ is never written to).
# Crash/timeout/OOM reproducers go to build-fuzz/artifacts/. Exit status: 0 if nothing was found, else non-zero.
# Reproduce one: build-fuzz/tests/fuzz/fuzz_urdf build-fuzz/artifacts/crash-...
set -euo pipefail

seconds="${1:-60}"
[[ "$seconds" =~ ^[0-9]+$ ]] || { echo "usage: $0 [SECONDS]" >&2; exit 2; }
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="$repo/build-fuzz"
cxx="${CXX_FUZZ:-clang++}"
command -v "$cxx" >/dev/null || { echo "fuzz-urdf.sh: $cxx not found (apt install clang libclang-rt-14-dev)" >&2; exit 2; }

echo "=== build-fuzz: configure ($cxx)" >&2
cmake -S "$repo" -B "$out" -G Ninja -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_BUILD_TYPE= -DUNIDYN_FUZZ=ON \
  -DUNIDYN_BUILD_TESTS=OFF -DUNIDYN_BUILD_EXAMPLES=OFF -DUNIDYN_BUILD_TOOLS=OFF >&2
echo "=== build-fuzz: build fuzz_urdf" >&2
cmake --build "$out" --target fuzz_urdf -j2 >&2

# working corpus: seeded from the repo every run (files already there, found by earlier runs, are kept)
mkdir -p "$out/corpus" "$out/artifacts"
cp -n "$repo"/tests/fuzz/corpus/* "$out/corpus/"
log="$out/fuzz-$(date +%Y%m%d-%H%M%S).log"

echo "=== fuzz_urdf: ${seconds}s, log $log" >&2
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=0}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
status=0
"$out/tests/fuzz/fuzz_urdf" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
  -dict="$repo/tests/fuzz/urdf.dict" -artifact_prefix="$out/artifacts/" -print_final_stats=1 \
  "$out/corpus" >"$log" 2>&1 || status=$?

# libFuzzer's last status line and its final stats
grep -E '^#[0-9]+' "$log" | tail -n 1 || true
grep -E '^stat::' "$log" || true
echo "corpus: $(find "$out/corpus" -type f | wc -l) files in $out/corpus" >&2

new_artifacts=$(find "$out/artifacts" -type f -newer "$log" 2>/dev/null | wc -l)
if ((status != 0)); then
  echo "fuzz_urdf: FAILED (exit status $status); see $log" >&2
  grep -E 'ERROR: |BUG: |SUMMARY: |Test unit written to' "$log" >&2 || true
  exit "$status"
fi
if ((new_artifacts > 0)); then
  echo "fuzz_urdf: FAILED: $new_artifacts new artifact(s) in $out/artifacts" >&2
  exit 1
fi
echo "fuzz_urdf: no crashes in ${seconds}s" >&2
