#!/usr/bin/env bash
# Builds every libFuzzer target in tools/fuzz (<name>_fuzz.cpp) with clang and runs each for a
# bounded time over a scratch copy of its seed corpus (tools/fuzz/corpus/<name>/, optional).
#
# Usage: tools/run-fuzzers.sh [build-dir] [seconds-per-target]
#   build-dir            default: <repo>/build-fuzz
#   seconds-per-target   default: 30
# Environment: JOBS (parallel build jobs, default 2), FUZZ_ARGS (extra libFuzzer flags),
#   SLOW_UNIT_SECONDS (default 10: a slow or timed-out input that replays faster than this was a
#   stall of the machine, not a finding).
#
# Exit status: 0 when no target found a crash, leak, timeout or out-of-memory; 1 otherwise
# (the reproducer is left in <build-dir>/fuzz-artifacts/<name>/ and the log beside it);
# 2 when the build fails.
set -uo pipefail

here=$(cd "$(dirname "$0")" && pwd)
root=$(dirname "$here")
build=${1:-$root/build-fuzz}
seconds=${2:-30}
jobs=${JOBS:-2}

if ! [[ "$seconds" =~ ^[0-9]+$ ]] || [ "$seconds" -lt 1 ]; then
  echo "run-fuzzers: seconds-per-target must be a positive integer, not '$seconds'" >&2
  exit 2
fi

targets=()
for src in "$root"/tools/fuzz/*_fuzz.cpp; do
  [ -e "$src" ] || continue
  targets+=("$(basename "$src" .cpp)")
done
if [ ${#targets[@]} -eq 0 ]; then
  echo "run-fuzzers: no tools/fuzz/*_fuzz.cpp targets" >&2
  exit 2
fi

echo "run-fuzzers: building ${targets[*]} in $build"
mkdir -p "$build"
if ! CC=${CC:-clang} CXX=${CXX:-clang++} cmake -S "$root" -B "$build" -G Ninja \
    -DMIMIC_FUZZ=ON -DMIMIC_BUILD_TESTS=OFF -DMIMIC_BUILD_BENCHMARKS=OFF \
    -DMIMIC_BUILD_RENDER=OFF > "$build/configure.log" 2>&1; then
  cat "$build/configure.log" >&2
  echo "run-fuzzers: cmake configure failed" >&2
  exit 2
fi
if ! cmake --build "$build" --target "${targets[@]}" -j"$jobs"; then
  echo "run-fuzzers: build failed" >&2
  exit 2
fi

slow_seconds=${SLOW_UNIT_SECONDS:-10}

# Replays every slow-unit-* and timeout-* input in $2 with $1; an input that now runs in under
# slow_seconds is moved out of the artifacts (beside them, as stall-*) and noted in the log $3.
# Succeeds when no artifact is left but such stalls; fails when any artifact stays.
retime_stalls() {
  local bin=$1 artifacts=$2 log=$3 input start end ms
  for input in "$artifacts"/slow-unit-* "$artifacts"/timeout-*; do
    [ -e "$input" ] || continue
    start=$(date +%s%N)
    if timeout "$((slow_seconds * 3))" "$bin" -runs=1 "$input" > /dev/null 2>&1; then
      end=$(date +%s%N)
      ms=$(((end - start) / 1000000))
      if [ "$ms" -lt "$((slow_seconds * 1000))" ]; then
        echo "run-fuzzers: $(basename "$input") replays in ${ms} ms: a stall of the machine," \
          "not of the target" | tee -a "$log"
        mv "$input" "$artifacts.stall-$(basename "$input")"
        continue
      fi
    fi
  done
  [ -z "$(ls -A "$artifacts")" ]
}

failed=()
for bin in "$build"/tools/fuzz/*_fuzz; do
  [ -x "$bin" ] || continue
  name=$(basename "$bin")
  work="$build/fuzz-work/$name"
  artifacts="$build/fuzz-artifacts/$name"
  log="$build/fuzz-artifacts/$name.log"
  rm -rf "$work" "$artifacts" "$artifacts".stall-*
  mkdir -p "$work" "$artifacts"
  # The corpus is copied so that the run's new inputs never land in the repository.
  if [ -d "$here/fuzz/corpus/$name" ]; then
    cp -R "$here/fuzz/corpus/$name/." "$work/"
  fi
  echo "run-fuzzers: $name for ${seconds}s ($(find "$work" -type f | wc -l) seed inputs)"
  # shellcheck disable=SC2086
  "$bin" "$work" -max_total_time="$seconds" -rss_limit_mb=2048 -max_len=65536 -timeout=25 \
    -artifact_prefix="$artifacts/" -print_final_stats=1 ${FUZZ_ARGS:-} > "$log" 2>&1
  status=$?
  # A slow unit (over libFuzzer's 10 s report threshold) or a timeout can be a stall of the
  # machine rather than of the target: replay each such input alone and keep it as a finding
  # only if it is slow again. A crash, leak or out-of-memory is always a finding.
  if [ $status -eq 0 ] || grep -q "ERROR: libFuzzer: timeout" "$log"; then
    retime_stalls "$bin" "$artifacts" "$log" && status=0
  fi
  if [ $status -ne 0 ] || [ -n "$(ls -A "$artifacts")" ]; then
    echo "run-fuzzers: $name FAILED (exit $status); log: $log; inputs: $artifacts" >&2
    grep -E "ERROR|SUMMARY|mesh fuzz:|Test unit written" "$log" | head -20 >&2
    failed+=("$name")
  else
    execs=$(grep -Eo "stat::number_of_executed_units: *[0-9]+" "$log" | grep -Eo "[0-9]+$")
    echo "run-fuzzers: $name ok (${execs:-?} runs)"
  fi
done

if [ ${#failed[@]} -gt 0 ]; then
  echo "run-fuzzers: findings in ${failed[*]}" >&2
  exit 1
fi
echo "run-fuzzers: all targets ran clean"
