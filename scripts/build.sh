#!/usr/bin/env bash
# Configures and builds libautosculpt in a build folder (incremental).
#   scripts/build.sh [--sanitize | --tsan] [--dir DIR] [--type TYPE] [targets...]
# Default: build/ in Release with tests, examples, benchmarks and (when GLFW and
# ImGui are present) the viewer.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
dir="$here/build"
type="Release"
extra=()
targets=()
# Sanitizer builds keep line tables only (-g1): enough for the reports' file:line
# stacks, and a fraction of full debug info's disk (the ASan build was 4.5 GB).
g1="-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O2 -g1 -DNDEBUG"
while [ $# -gt 0 ]; do
  case "$1" in
    --sanitize) dir="$here/build-asan"; type="RelWithDebInfo"
                extra+=(-DAUTOSCULPT_SANITIZE=ON -DAUTOSCULPT_BUILD_BENCHMARKS=OFF -DAUTOSCULPT_BUILD_EXAMPLES=OFF
                        -DAUTOSCULPT_BUILD_VIEWER=OFF "$g1"); shift ;;
    --tsan) dir="$here/build-tsan"; type="RelWithDebInfo"
            extra+=(-DAUTOSCULPT_TSAN=ON -DAUTOSCULPT_BUILD_BENCHMARKS=OFF -DAUTOSCULPT_BUILD_EXAMPLES=OFF "$g1"); shift ;;
    --dir) dir="$2"; shift 2 ;;
    --type) type="$2"; shift 2 ;;
    *) targets+=("$1"); shift ;;
  esac
done
jobs="$(nproc 2>/dev/null || echo 2)"
# ccache: paths under the checkout hashed relative to it, so a second clone
# (CI's fresh checkout) reuses what an earlier one compiled.
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$here}"
if [ ! -f "$dir/CMakeCache.txt" ]; then
  cmake -S "$here" -B "$dir" -DCMAKE_BUILD_TYPE="$type" "${extra[@]}" >/dev/null
fi
if [ ${#targets[@]} -eq 0 ]; then
  cmake --build "$dir" -j "$jobs"
else
  for t in "${targets[@]}"; do cmake --build "$dir" -j "$jobs" --target "$t"; done
fi
