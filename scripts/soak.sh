#!/usr/bin/env bash
# The long kill -9 soak (tests/viewer/soak.cpp): 2,000 scripted operations over
# up to 20 keyframes, killed with SIGKILL at 20 random points; every recovery
# must equal a clean replay of the operations finished before the kill, and the
# saved file a clean replay of all of them. ctest runs a short version
# ("viewer soak: short"). Builds build/ (Release) first.
#   scripts/soak.sh [--ops N] [--kills K] [--seed S] [--frames F]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$here/scripts/build.sh" viewer_soak
dir="$(mktemp -d "${TMPDIR:-/tmp}/autosculpt-soak-XXXXXX")"
trap 'rm -rf "$dir"' EXIT
args=(--ops 2000 --kills 20 --seed "${SOAK_SEED:-1}" --frames 20)
"$here/build/bin/viewer_soak" "$dir/run" "${args[@]}" "$@"
