"""Installs the add-on zip through Blender's preferences and enables it (run by ./dev.sh):
    blender -b --python-exit-code 1 --python scripts/install_addon.py -- shapeblend-addon.zip
Runs with the user's preferences (no --factory-startup) so that enabling it is saved there."""
import sys

import addon_utils
import bpy

zip_path = sys.argv[sys.argv.index("--") + 1]
bpy.ops.preferences.addon_install(filepath=zip_path, overwrite=True)
module = addon_utils.enable("shapeblend", default_set=True, handle_error=lambda error: sys.exit(f"enabling failed: {error}"))
if module is None:
    sys.exit("shapeblend could not be enabled")
bpy.ops.wm.save_userpref()
print(f"installed and enabled shapeblend {module.__version__} from {zip_path}")
