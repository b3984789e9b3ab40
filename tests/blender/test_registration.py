"""Registration: the operator, panel and scene settings; disable/enable; installing from a zip."""
import hashlib
import json
import os
import subprocess
import sys
import textwrap
import zipfile

import addon_utils
import bpy
import pytest

import helpers
import shapeblend
from helpers import ADDON, enable_addon
from shapeblend import samples
from shapeblend.props import morph_options
from shapeblend.ui import SHAPEBLEND_PT_morph

OPERATOR_OPTIONS = ("source", "target", *morph_options())


def operator_properties():
    return helpers.operator_properties("shapeblend.morph")


def test_operator_panel_and_settings_are_registered():
    assert set(operator_properties()) == set(OPERATOR_OPTIONS)
    assert hasattr(bpy.types, "SHAPEBLEND_PT_morph")
    assert SHAPEBLEND_PT_morph.is_registered
    assert (SHAPEBLEND_PT_morph.bl_space_type, SHAPEBLEND_PT_morph.bl_region_type) == ('VIEW_3D', 'UI')
    settings = bpy.context.scene.shapeblend
    assert type(settings).__name__ == "ShapeblendSettings"
    assert isinstance(bpy.types.Scene.bl_rna.properties["shapeblend"], bpy.types.PointerProperty)


def test_panel_settings_have_the_operator_defaults():
    settings = bpy.context.scene.shapeblend
    properties = operator_properties()
    for name in morph_options():
        assert getattr(settings, name) == properties[name].default, name
    assert (settings.key_count, settings.method, settings.part_source, settings.alignment) == \
        (6, 'VERTEX_BLEND', 'AUTO', 'PCA')
    assert settings.source_object is None and settings.model_name("source") == ""


def test_panel_settings_are_saved_with_the_file(tmp_path):
    box = helpers.add_sample(samples.box(), "Box")
    settings = bpy.context.scene.shapeblend
    settings.source_object = box
    settings.key_count = 9
    collection = bpy.data.collections.new("Shelf")
    bpy.context.scene.collection.children.link(collection)
    settings.target_collection = collection
    assert (settings.model_name("source"), settings.model_name("target")) == ("Box", "Shelf")
    path = str(tmp_path / "settings.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path)
    bpy.ops.wm.open_mainfile(filepath=path)
    settings = bpy.context.scene.shapeblend
    assert (settings.key_count, settings.source_object.name, settings.target_collection.name) == (9, "Box", "Shelf")


def draw_panel():
    return helpers.draw_panel(SHAPEBLEND_PT_morph)


def test_panel_draws_every_setting_and_passes_them_to_the_operator(box_and_sphere):
    box, sphere = box_and_sphere
    settings = bpy.context.scene.shapeblend
    settings.source_object, settings.target_object, settings.keyframe = box, sphere, True
    log = draw_panel()
    shown = {entry[1] for entry in log if entry[0] == "prop"}
    assert {"source_object", "target_object", "key_count", "method", "frame_start", "frame_end"} <= shown
    morph_button = log.index(("operator", "shapeblend.morph"))  # (the pair list's buttons set their own action)
    following = next((i for i in range(morph_button + 1, len(log)) if log[i][0] == "operator"), len(log))
    passed = {entry[1]: entry[2] for entry in log[morph_button:following] if entry[0] == "set"}
    assert passed["source"] == "Box" and passed["target"] == "Sphere"
    assert set(passed) == set(OPERATOR_OPTIONS)
    assert ("operator", "shapeblend.morph") in log
    # with a morph result active, the panel shows its slider
    bpy.ops.shapeblend.morph(source="Box", target="Sphere")
    log = draw_panel()
    assert ("prop", '["morph"]') in log
    assert ("label", "Box → Sphere") in log


def test_disable_and_enable_round_trip(box_and_sphere):
    assert addon_utils.check(ADDON)[1]
    addon_utils.disable(ADDON, default_set=False)
    assert not addon_utils.check(ADDON)[1]
    assert not hasattr(bpy.types.Scene, "shapeblend")
    assert not hasattr(bpy.types, "SHAPEBLEND_PT_morph")
    with pytest.raises((AttributeError, KeyError, RuntimeError)):
        bpy.ops.shapeblend.morph.get_rna_type()
    enable_addon()
    assert hasattr(bpy.types, "SHAPEBLEND_PT_morph")
    assert bpy.context.scene.shapeblend.key_count == 6
    assert bpy.ops.shapeblend.morph(source="Box", target="Sphere") == {'FINISHED'}
    # the module's own entry points, twice over
    shapeblend.unregister()
    shapeblend.register()
    shapeblend.unregister()
    shapeblend.register()
    assert bpy.ops.shapeblend.morph(source="Box", target="Sphere", key_count=3) == {'FINISHED'}


# ---- installing from a zip ----------------------------------------------------------

#: Put before the install scripts: a box and a ball as objects, morphed (the add-on's modules given).
MORPH_BOX_AND_BALL = textwrap.dedent('''
    def morph_box_and_ball(mesh_io, samples):
        for name, sample, x in (("Box", samples.box(), 0.0), ("Ball", samples.uv_sphere(), 3.0)):
            ob = bpy.data.objects.new(name, mesh_io.new_mesh(name, sample.vertices, sample.face_indices,
                                                             sample.face_offsets))
            ob.location.x = x
            bpy.context.scene.collection.objects.link(ob)
        morphed = sorted(bpy.ops.shapeblend.morph(source="Box", target="Ball", key_count=4))
        return morphed, len(bpy.data.objects["Box_to_Ball"].data.shape_keys.key_blocks)
''')

INSTALL_SCRIPT = MORPH_BOX_AND_BALL + textwrap.dedent('''
    """Runs in a fresh Blender process whose user scripts folder is a temporary one."""
    import importlib.util, json, os, sys
    import bpy
    import addon_utils

    zip_path, out_path, scripts = sys.argv[-3:]
    report = {"user_scripts": bpy.utils.user_resource('SCRIPTS')}
    elsewhere = importlib.util.find_spec("shapeblend")
    report["found_before_install"] = elsewhere.origin if elsewhere else None
    result = bpy.ops.preferences.addon_install(filepath=zip_path, overwrite=True)
    report["install"] = sorted(result)
    addons = os.path.join(scripts, "addons")
    if elsewhere is not None:  # a pip-installed shapeblend would shadow the add-on folder: test the zip's copy
        sys.path.insert(0, addons)
    errors = []
    module = addon_utils.enable("shapeblend", default_set=False, handle_error=errors.append)
    report["enable_errors"] = [repr(e) for e in errors]
    report["module_file"] = getattr(module, "__file__", None)
    report["check"] = list(addon_utils.check("shapeblend"))
    if module is not None:
        from shapeblend import mesh_io, samples
        report["morph"], report["keys"] = morph_box_and_ball(mesh_io, samples)
    with open(out_path, "w") as f:
        json.dump(report, f)
''')


def folder_digest(path):
    """Names, sizes and contents of the files under `path` (None if it does not exist)."""
    if not os.path.isdir(path):
        return None
    digest = hashlib.sha256()
    for root, dirs, files in sorted(os.walk(path)):
        dirs.sort()
        for name in sorted(files):
            full = os.path.join(root, name)
            digest.update(os.path.relpath(full, path).encode())
            with open(full, "rb") as f:
                digest.update(f.read())
    return digest.hexdigest()


def build_zip(package_folder, path):
    """A zip of the installed package, as released: shapeblend/… without caches."""
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as archive:
        for root, dirs, files in os.walk(package_folder):
            dirs[:] = [d for d in dirs if d != "__pycache__"]
            for name in files:
                if not name.endswith(".pyc"):
                    full = os.path.join(root, name)
                    archive.write(full, os.path.join("shapeblend", os.path.relpath(full, package_folder)))
    return path


def blender_command(script, *args):
    """The same host in a new process: the Blender binary, or this Python with the bpy module."""
    if bpy.app.binary_path and not os.path.basename(bpy.app.binary_path).startswith("python"):
        return [bpy.app.binary_path, "-b", "--factory-startup", "--python-exit-code", "1", "--python", script,
                "--", *args]
    return [sys.executable, script, *args]


def test_install_from_the_file_users_get(tmp_path):
    """Blender 3.4: the legacy add-on zip through the preferences; 4.2+: the built extension file through
    Install from Disk (each host tests the file its users install)."""
    if helpers.EXTENSION:
        install_extension_in_a_new_profile(tmp_path)
    else:
        install_legacy_zip_through_the_preferences(tmp_path)


def install_legacy_zip_through_the_preferences(tmp_path):
    package = os.path.dirname(shapeblend.__file__)
    archive = build_zip(package, str(tmp_path / "shapeblend.zip"))
    with zipfile.ZipFile(archive) as z:
        names = set(z.namelist())
    assert "shapeblend/__init__.py" in names and any(n.startswith("shapeblend/_core") for n in names)

    scripts, config = tmp_path / "user_scripts", tmp_path / "user_config"
    (scripts / "addons").mkdir(parents=True)  # Blender falls back to the real user folder if it is missing
    real_scripts = bpy.utils.user_resource('SCRIPTS')
    real_before = folder_digest(real_scripts)
    script, out = tmp_path / "install.py", tmp_path / "report.json"
    script.write_text(INSTALL_SCRIPT)
    env = dict(os.environ, BLENDER_USER_SCRIPTS=str(scripts), BLENDER_USER_CONFIG=str(config))
    # drop PYTHONPATH entries that hold a shapeblend package: the new process must use the zip's copy
    env["PYTHONPATH"] = os.pathsep.join(p for p in env.get("PYTHONPATH", "").split(os.pathsep)
                                        if p and not os.path.isdir(os.path.join(p, "shapeblend")))
    process = subprocess.run(blender_command(str(script), archive, str(out), str(scripts)), env=env,
                             capture_output=True, text=True, timeout=120)
    assert process.returncode == 0, process.stdout[-3000:] + process.stderr[-3000:]
    report = json.loads(out.read_text())
    assert report["user_scripts"] == str(scripts)
    found = report["found_before_install"]  # only a pip-installed shapeblend, never the real add-on folder
    assert found is None or not found.startswith(real_scripts), found
    assert report["install"] == ["FINISHED"]
    installed = scripts / "addons" / "shapeblend"
    assert (installed / "__init__.py").is_file() and list(installed.glob("_core*.so"))
    assert report["enable_errors"] == [], report
    assert report["module_file"] == str(installed / "__init__.py"), report
    assert report["check"] == [False, True]  # loaded, not saved as a default in the preferences
    assert (report["morph"], report["keys"]) == (["FINISHED"], 4)
    assert folder_digest(real_scripts) == real_before  # the real user folder was not touched


EXTENSION_SCRIPT = MORPH_BOX_AND_BALL + textwrap.dedent('''
    """Runs in a fresh bpy process whose user profile (BLENDER_USER_RESOURCES) is a new, empty folder."""
    import json, os, sys
    import bpy
    import addon_utils

    zip_path, out_path = sys.argv[-2:]
    report = {"resources": bpy.utils.resource_path('USER')}
    result = bpy.ops.extensions.package_install_files(filepath=zip_path, repo="user_default", enable_on_install=True)
    report["install"] = sorted(result)
    module = sys.modules.get("bl_ext.user_default.shapeblend")
    report["module_file"] = getattr(module, "__file__", None)
    report["check"] = list(addon_utils.check("bl_ext.user_default.shapeblend"))
    if module is not None:
        report["core_file"] = module._core.__file__
        report["manifest_version"] = module.bl_info["version"] if hasattr(module, "bl_info") else None
        import importlib
        report["morph"], report["keys"] = morph_box_and_ball(
            *(importlib.import_module(f"bl_ext.user_default.shapeblend.{name}") for name in ("mesh_io", "samples")))
    with open(out_path, "w") as f:
        json.dump(report, f)
''')


def install_extension_in_a_new_profile(tmp_path):
    with zipfile.ZipFile(helpers.EXTENSION) as z:
        names = set(z.namelist())
    assert {"blender_manifest.toml", "__init__.py", "ops.py"} <= names
    assert not any(n.endswith(".so") for n in names)  # the engine comes only as the bundled wheels
    wheels = sorted(n for n in names if n.startswith("wheels/"))
    assert wheels and all("manylinux" in n and n.endswith(".whl") for n in wheels), wheels
    profile = tmp_path / "profile"
    profile.mkdir()
    script, out = tmp_path / "install.py", tmp_path / "report.json"
    script.write_text(EXTENSION_SCRIPT)
    env = dict(os.environ, BLENDER_USER_RESOURCES=str(profile))
    process = subprocess.run([sys.executable, str(script), helpers.EXTENSION, str(out)], env=env,
                             capture_output=True, text=True, timeout=300)
    assert process.returncode == 0, process.stdout[-3000:] + process.stderr[-3000:]
    report = json.loads(out.read_text())
    assert report["install"] == ["FINISHED"]
    installed = profile / "extensions" / "user_default" / "shapeblend"
    assert report["module_file"] == str(installed / "__init__.py"), report
    assert report["check"][1], report  # loaded
    site = profile / "extensions" / ".local" / "lib" / f"python{sys.version_info[0]}.{sys.version_info[1]}" / "site-packages"
    assert report["core_file"].startswith(str(site / "shapeblend_engine")), report  # the bundled wheel's engine
    assert (report["morph"], report["keys"]) == (["FINISHED"], 4)
