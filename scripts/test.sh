#!/usr/bin/env bash
# Quick start 2: install what is missing, build, run the whole test suite with ctest.
#   scripts/test.sh             Release build in build/
#   scripts/test.sh --sanitize  ASan + UBSan build in build-asan/
#   scripts/test.sh --tsan      ThreadSanitizer build in build-tsan/: the test
#                               programs whose code shares data between threads
#                               (test_sculpt: the document's snapshots; test_editing:
#                               the suggestion and save workers, the journal;
#                               test_viewer and the short soak: the viewer's worker).
#                               The single-threaded areas (core, mesh, io, predict,
#                               similarity, autocomplete, the CLI) run under ASan +
#                               UBSan only; so do the display tests (Mesa's llvmpipe
#                               threads are not instrumented) and the consumer
#                               tests. Any report fails.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# Read before OMP_NUM_THREADS is set below: GNU nproc honours it (the TSan suite
# ran one test at a time for sessions because of that).
jobs="$(nproc 2>/dev/null || echo 2)"
bash "$here/scripts/install-deps.sh"
if [ "${1:-}" = "--tsan" ]; then
  dir="$here/build-tsan"
  bash "$here/scripts/build.sh" --tsan test_sculpt test_editing test_viewer viewer_soak
  if command -v npm >/dev/null 2>&1 && [ ! -f "$dir/node/node_modules/gltf-validator/package.json" ]; then
    npm install --silent --no-audit --no-fund --prefix "$dir/node" gltf-validator@2.0.0-dev.3.10 >/dev/null 2>&1 \
      || echo "test.sh: could not install gltf-validator; the tests that need it will say so" >&2
  fi
  # halt_on_error: a report fails its test; history for the second stack of a race.
  export TSAN_OPTIONS="${TSAN_OPTIONS:-halt_on_error=1:second_deadlock_stack=1:history_size=4}"
  # CHOLMOD (under Ceres and the deformation solver) parallelises with OpenMP;
  # Debian's libgomp is not instrumented, so TSan cannot see its barriers and
  # reports races inside cholmod_* that are not ours. One OpenMP thread: our
  # own threads (the viewer's worker, the journal) are still all checked.
  export OMP_NUM_THREADS=1 OMP_THREAD_LIMIT=1
  cd "$dir"
  ctest --output-on-failure -j "$jobs" --timeout 1800 \
    -E "^viewer display|install_consumer|header_only_consumer|session_format_spec_copy|_NOT_BUILT"
  exit $?
fi
dir="$here/build"
if [ "${1:-}" = "--sanitize" ]; then dir="$here/build-asan"; fi
bash "$here/scripts/build.sh" "$@"
# CI compiles and tests the optional tablet example too (examples/tablet/; needs the viewer and libXi).
cmake -S "$here" -B "$dir" -DAUTOSCULPT_BUILD_TABLET_EXAMPLE=ON >/dev/null && cmake --build "$dir" -j "$jobs"
# The Khronos glTF-Validator (npm) for the export tests; skipped without node.
if command -v npm >/dev/null 2>&1 && [ ! -f "$dir/node/node_modules/gltf-validator/package.json" ]; then
  npm install --silent --no-audit --no-fund --prefix "$dir/node" gltf-validator@2.0.0-dev.3.10 >/dev/null 2>&1 \
    || echo "test.sh: could not install gltf-validator; the tests that need it will say so" >&2
fi
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
cd "$dir"
ctest --output-on-failure -j "$jobs" --timeout 900
