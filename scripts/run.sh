#!/usr/bin/env bash
# Quick start 1: install what is missing, build (Release), run the main job:
#  - with a display (DISPLAY set): the viewer on the bundled example session;
#  - without one: the headless demo over it (loads it, predicts its last
#    frame, prints what it predicted and how long it took).
#   scripts/run.sh [SESSION]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$here/scripts/install-deps.sh"
session="${1:-$here/examples/sessions/demo.autosculpt.json}"
if [ -n "${DISPLAY:-}" ]; then
  if bash "$here/scripts/build.sh" autosculpt-viewer && [ -x "$here/build/bin/autosculpt-viewer" ]; then
    exec "$here/build/bin/autosculpt-viewer" "$session"
  fi
  echo "run.sh: the viewer was not built (GLFW or Dear ImGui missing); running the headless demo" >&2
fi
bash "$here/scripts/build.sh" autosculpt_cli
exec "$here/build/bin/autosculpt" demo "$session"
