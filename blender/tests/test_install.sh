#!/usr/bin/env bash
# ctest blender_addon_install: scripts/build-blender-addon.sh --install into a throwaway
# Blender user folder (BLENDER_USER_SCRIPTS, BLENDER_USER_CONFIG), then a fresh
# `blender -b` must find the add-on enabled there and its module importable.
#   test_install.sh SOURCE_DIR BUILD_DIR
set -euo pipefail
src=$1 build=$2
home="$build/blender/install_test"
rm -rf "$home"
mkdir -p "$home/scripts" "$home/config"
export BLENDER_USER_SCRIPTS="$home/scripts" BLENDER_USER_CONFIG="$home/config"
cd "$src"
BUILD_DIR="$build" AUTOSCULPT_SKIP_BUILD=1 bash scripts/build-blender-addon.sh --install
test -f "$home/scripts/addons/autosculpt_addon/__init__.py" || { echo "FAIL: not installed in $home/scripts/addons"; exit 1; }
test -f "$home/config/userpref.blend" || { echo "FAIL: no userpref.blend in $home/config"; exit 1; }
blender -b --python-exit-code 1 --python-expr "
import addon_utils, bpy, os
loaded, enabled = addon_utils.check('autosculpt_addon')
assert enabled and loaded, ('not enabled from the user preferences', loaded, enabled)
import autosculpt_addon, autosculpt
scripts = os.path.realpath(os.environ['BLENDER_USER_SCRIPTS'])
assert os.path.realpath(autosculpt_addon.__file__).startswith(scripts), autosculpt_addon.__file__
assert os.path.realpath(autosculpt.__file__).startswith(scripts), autosculpt.__file__
from autosculpt_addon.controller import controller
assert controller.error is None, controller.error
print('blender_addon_install: ok: enabled from', os.path.dirname(autosculpt_addon.__file__))
" 2>&1 | grep "blender_addon_install\|Error\|Traceback\|assert" ; test "${PIPESTATUS[0]}" -eq 0
