#!/usr/bin/env bash
# Builds the libFuzzer harnesses with clang and runs each for SECONDS (default 30)
# from its seed corpus in fuzz/corpus/<name>/. New inputs go to a scratch corpus
# in build-fuzz/corpus/<name>/, never into the repository; crashes are written
# to build-fuzz/artifacts/ and make the script fail.
#   scripts/fuzz.sh [SECONDS] [NAME...]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
secs="${1:-30}"; shift || true
dir="$here/build-fuzz"
if [ ! -f "$dir/CMakeCache.txt" ]; then
  CXX=clang++ cmake -S "$here" -B "$dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DAUTOSCULPT_BUILD_FUZZERS=ON -DAUTOSCULPT_BUILD_TESTS=OFF -DAUTOSCULPT_BUILD_EXAMPLES=OFF \
    -DAUTOSCULPT_BUILD_BENCHMARKS=OFF -DAUTOSCULPT_BUILD_VIEWER=OFF >/dev/null
fi
names=("$@")
if [ ${#names[@]} -eq 0 ]; then
  for f in "$here"/fuzz/fuzz_*.cpp; do n="$(basename "$f" .cpp)"; names+=("${n#fuzz_}"); done
fi
targets=()
for n in "${names[@]}"; do targets+=(--target "fuzz_$n"); done
cmake --build "$dir" -j "$(nproc 2>/dev/null || echo 2)" "${targets[@]}"
mkdir -p "$dir/artifacts"
# One harness per core at a time (each libFuzzer run is one process).
run_one() {
  local n="$1"
  mkdir -p "$dir/corpus/$n"
  local dict=()
  if [ -f "$here/fuzz/$n.dict" ]; then dict=(-dict="$here/fuzz/$n.dict"); fi
  UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 "$dir/fuzz/fuzz_$n" -max_total_time="$secs" -rss_limit_mb=2048 \
    -timeout=10 -print_final_stats=1 "${dict[@]}" \
    -artifact_prefix="$dir/artifacts/$n-" "$dir/corpus/$n" "$here/fuzz/corpus/$n" \
    >"$dir/$n.log" 2>&1
}
jobs="$(nproc 2>/dev/null || echo 2)"
status=0
for ((i = 0; i < ${#names[@]}; i += jobs)); do
  pids=()
  batch=("${names[@]:i:jobs}")
  for n in "${batch[@]}"; do
    echo "fuzz: $n for ${secs}s"
    run_one "$n" &
    pids+=($!)
  done
  for k in "${!batch[@]}"; do
    n="${batch[$k]}"
    if ! wait "${pids[$k]}"; then
      echo "fuzz: $n FAILED; see $dir/$n.log and $dir/artifacts/" >&2
      tail -n 30 "$dir/$n.log" >&2
      status=1
    else
      echo "fuzz: $n: $(grep -E '^Done [0-9]+ runs' "$dir/$n.log" || echo 'no summary line')"
    fi
  done
done
exit $status
