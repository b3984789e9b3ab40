"""Runs the add-on tests where users run Shapeblend: the built extension file installed into a fresh
user profile of the PyPI `bpy` module (Blender 4.2+ as a Python module), in an environment that holds
only bpy and pytest, so the engine that runs is the extension's own bundled wheel.

    python tests/blender/run_in_extension_host.py build/dist/shapeblend-<version>.zip [pytest args]

The profile is a new temporary folder (BLENDER_USER_RESOURCES, set before bpy is imported); the
extension is installed like *Get Extensions ▸ Install from Disk* (bpy.ops.extensions.package_install_files
into the "user_default" repository) and enabled, then the tests of this folder run (conftest.py and
helpers.py find the add-on as bl_ext.user_default.shapeblend).
"""
import os
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
REPOSITORY = "user_default"


def main() -> int:
    if len(sys.argv) < 2 or not sys.argv[1].endswith(".zip"):
        sys.exit(__doc__)
    extension, args = os.path.abspath(sys.argv[1]), sys.argv[2:]
    profile = tempfile.mkdtemp(prefix="shapeblend-profile-")
    os.environ["BLENDER_USER_RESOURCES"] = profile  # read when bpy starts: a fresh user profile
    for part in ("SCRIPTS", "CONFIG", "DATAFILES", "EXTENSIONS"):  # (these would override parts of it)
        os.environ.pop(f"BLENDER_USER_{part}", None)
    os.environ["SHAPEBLEND_EXTENSION"] = extension  # for the tests that install it again in a new process
    import bpy
    for name in ("shapeblend", "shapeblend_engine"):
        if name in sys.modules or any(os.path.isdir(os.path.join(p, name)) for p in sys.path if p):
            sys.exit(f"this environment already provides a '{name}' package; the extension must bring its own")
    if not os.path.isfile(extension):
        sys.exit(f"there is no extension file {extension}; build it first (./dev.sh setup)")
    result = bpy.ops.extensions.package_install_files(filepath=extension, repo=REPOSITORY, enable_on_install=True)
    installed = os.path.join(bpy.utils.user_resource('EXTENSIONS'), REPOSITORY, "shapeblend", "blender_manifest.toml")
    if result != {'FINISHED'} or not os.path.isfile(installed):  # (FINISHED also when extracting failed)
        sys.exit(f"installing {extension} returned {result}; {installed} is {'there' if os.path.isfile(installed) else 'missing'}")
    os.environ["SHAPEBLEND_ADDON"] = f"bl_ext.{REPOSITORY}.shapeblend"
    print(f"installed {os.path.basename(extension)} into the fresh profile {profile} (bpy {bpy.app.version_string})")
    import pytest
    if not any(os.path.exists(arg.split("::")[0]) for arg in args):
        args.append(HERE)
    return int(pytest.main(args))


if __name__ == "__main__":
    sys.exit(main())
