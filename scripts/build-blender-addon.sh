#!/usr/bin/env bash
# Builds the Python module and the Blender add-on zip: build/autosculpt_addon.zip.
#   bash scripts/build-blender-addon.sh            # build the zip
#   bash scripts/build-blender-addon.sh --install  # and install + enable it in your Blender
# The module is compiled for this machine's Python 3; Blender must embed the same
# minor version (Debian's blender 3.4 embeds the system Python 3.11).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${BUILD_DIR:-build}
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DAUTOSCULPT_BUILD_TABLET_EXAMPLE=OFF >/dev/null
cmake --build "$build" -j"${JOBS:-2}" --target autosculpt_blender_addon
zip="$PWD/$build/autosculpt_addon.zip"
/usr/bin/env python3 - "$build/blender/addons" "$zip" <<'PY'
import os, sys, zipfile
root, out = sys.argv[1], sys.argv[2]
with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as z:
    for d, _, files in os.walk(os.path.join(root, "autosculpt_addon")):
        for f in sorted(files):
            if f.endswith(".pyc"):
                continue
            p = os.path.join(d, f)
            z.write(p, os.path.relpath(p, root))
print("wrote", out)
PY
if [ "${1:-}" = "--install" ]; then
  blender -b --factory-startup=0 --python-expr "import bpy; bpy.ops.preferences.addon_install(filepath='$zip', overwrite=True); bpy.ops.preferences.addon_enable(module='autosculpt_addon'); bpy.ops.wm.save_userpref(); print('autosculpt add-on installed and enabled')" 2>&1 | grep -i "autosculpt\|error" || true
fi
