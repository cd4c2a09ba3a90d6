#!/usr/bin/env bash
# Builds the Python module and the Blender add-on zip: build/autosculpt_addon.zip.
#   bash scripts/build-blender-addon.sh            # build the zip
#   bash scripts/build-blender-addon.sh --install  # and install + enable it in your Blender
# The module is compiled for this machine's Python 3; Blender must embed the same
# minor version (Debian's blender 3.4 embeds the system Python 3.11).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${BUILD_DIR:-build}
if [ -n "${AUTOSCULPT_SKIP_BUILD:-}" ] && [ -d "$build/blender/addons/autosculpt_addon/lib" ]; then
  :  # the ctest entry: the build tree has the add-on laid out already
else
  cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DAUTOSCULPT_BUILD_TABLET_EXAMPLE=OFF >/dev/null
  cmake --build "$build" -j"${JOBS:-2}" --target autosculpt_blender_addon
fi
case "$build" in /*) zip="$build/autosculpt_addon.zip" ;; *) zip="$PWD/$build/autosculpt_addon.zip" ;; esac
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
  # Installs into Blender's user scripts folder and enables it in the user preferences
  # (BLENDER_USER_SCRIPTS / BLENDER_USER_CONFIG choose other folders, as Blender documents).
  blender -b --python-exit-code 1 --python-expr "
import bpy, addon_utils
bpy.ops.preferences.addon_install(filepath='$zip', overwrite=True)
bpy.ops.preferences.addon_enable(module='autosculpt_addon')
loaded, enabled = addon_utils.check('autosculpt_addon')
if not (loaded and enabled):
    raise SystemExit('autosculpt add-on: installed but could not be enabled')
bpy.ops.wm.save_userpref()
print('autosculpt add-on installed in', bpy.utils.user_resource('SCRIPTS', path='addons'), 'and enabled')
" 2>&1 | grep -i "autosculpt\|error\|Traceback" || true
  test "${PIPESTATUS[0]}" -eq 0
fi
