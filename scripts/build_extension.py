"""Builds the Blender extension (4.2 and later) from built `shapeblend` wheels (run by ./dev.sh):

    python scripts/build_extension.py engine shapeblend-<v>-cp311-cp311-linux_x86_64.whl OUT_FOLDER
    python scripts/build_extension.py zip OUT.zip shapeblend-<v>-...whl ENGINE_WHEEL [ENGINE_WHEEL ...]

engine: the wheel's compiled engine (shapeblend/_core*.so with the typing stub and py.typed) becomes a
wheel of its own, `shapeblend_engine` (the add-on's Python files are the extension itself, so the engine
is all the wheel carries), which `auditwheel repair` makes self-contained in OUT_FOLDER: the Debian
libraries it links (OpenMesh, GMP) are copied into it and it is tagged manylinux for the glibc it needs.
Run it where the wheel was built (its libraries are that system's).

zip: extension/blender_manifest.toml with its `wheels` list filled in, the add-on's Python files from
the shapeblend wheel, and the engine wheels (one per CPython version: Blender installs the one that
fits its Python) under wheels/. The layout is the one `blender --command extension build` makes (files at
the zip's root); `blender --command extension validate OUT.zip` checks it.
"""
from __future__ import annotations

import base64
import csv
import hashlib
import io
import os
import re
import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
MANIFEST = REPO / "extension" / "blender_manifest.toml"
ENGINE = "shapeblend_engine"
#: Files of the engine wheel, from the shapeblend package of the built wheel.
ENGINE_FILES = re.compile(r"^shapeblend/(_core\.[^/]*\.so|_core\.pyi|py\.typed)$")


def wheel_tags(path: Path) -> tuple[str, str]:
    """(version, python-abi-platform tags) of a wheel file name."""
    name, version, *tags = path.name[:-len(".whl")].split("-")
    return version, "-".join(tags)


def record_line(name: str, data: bytes) -> list[str]:
    digest = base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=").decode()
    return [name, f"sha256={digest}", str(len(data))]


def engine_wheel(wheel: Path, folder: Path) -> Path:
    """The engine of `wheel` as the wheel shapeblend_engine-<version>-<same tags>.whl in `folder`."""
    version, tags = wheel_tags(wheel)
    info = f"{ENGINE}-{version}.dist-info"
    files = {f"{ENGINE}/__init__.py": b'"""shapeblend\'s native engine for the Blender extension (shapeblend_engine._core)."""\n'}
    with zipfile.ZipFile(wheel) as source:
        for name in source.namelist():
            if ENGINE_FILES.match(name) and not name.endswith("/"):
                files[f"{ENGINE}/{name.split('/', 1)[1]}"] = source.read(name)
    if not any(name.endswith(".so") for name in files):
        sys.exit(f"{wheel} holds no shapeblend/_core*.so")
    files[f"{info}/METADATA"] = (f"Metadata-Version: 2.1\nName: {ENGINE.replace('_', '-')}\nVersion: {version}\n"
                                 "Summary: shapeblend's native engine (CGAL, OpenMesh, Eigen) for its Blender "
                                 "extension\nLicense: GPL-3.0-or-later\nRequires-Python: >=3.11\n").encode()
    files[f"{info}/WHEEL"] = (f"Wheel-Version: 1.0\nGenerator: shapeblend scripts/build_extension.py\n"
                              f"Root-Is-Purelib: false\nTag: {tags}\n").encode()
    record = io.StringIO()
    writer = csv.writer(record, lineterminator="\n")
    for name, data in files.items():
        writer.writerow(record_line(name, data))
    writer.writerow([f"{info}/RECORD", "", ""])
    files[f"{info}/RECORD"] = record.getvalue().encode()
    out = folder / f"{ENGINE}-{version}-{tags}.whl"
    with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as target:
        for name, data in files.items():
            target.writestr(name, data)
    return out


def repaired(wheel: Path, folder: Path) -> Path:
    """auditwheel repair of `wheel` into `folder`: the Debian libraries bundled, the manylinux tag it earns."""
    before = set(folder.glob("*.whl"))
    env = dict(os.environ, PATH=os.pathsep.join([str(Path(sys.executable).parent), os.environ.get("PATH", "")]))
    result = subprocess.run([sys.executable, "-m", "auditwheel", "repair", "--wheel-dir", str(folder), str(wheel)],
                            capture_output=True, text=True, env=env)  # (patchelf from the venv's bin)
    if result.returncode != 0:
        sys.exit(f"auditwheel repair {wheel.name} failed:\n{result.stdout}{result.stderr}")
    made = sorted(set(folder.glob("*.whl")) - before)
    if len(made) != 1:
        sys.exit(f"auditwheel repair {wheel.name} made {[p.name for p in made]}")
    return made[0]


def manifest_text(wheels: list[str]) -> str:
    text = MANIFEST.read_text(encoding="utf-8")
    listed = "wheels = [\n" + "".join(f'  "./wheels/{name}",\n' for name in wheels) + "]"
    text, count = re.subn(r"^wheels = \[\]$", listed, text, flags=re.MULTILINE)
    if count != 1:
        sys.exit(f"{MANIFEST} must hold the line 'wheels = []' (the build fills it in)")
    return text


def add_on_files(wheel: Path) -> dict[str, bytes]:
    """The add-on's own files (the shapeblend package without the engine) from a built wheel."""
    with zipfile.ZipFile(wheel) as source:
        return {name.split("/", 1)[1]: source.read(name) for name in source.namelist()
                if name.startswith("shapeblend/") and not name.endswith("/") and not ENGINE_FILES.match(name)
                and "__pycache__" not in name}


def main(argv: list[str]) -> int:
    if len(argv) == 3 and argv[0] == "engine":
        folder = Path(argv[2])
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryDirectory() as temporary:
            engine = repaired(engine_wheel(Path(argv[1]), Path(temporary)), folder)
        print(f"built {engine}")
        return 0
    if len(argv) >= 4 and argv[0] == "zip" and argv[1].endswith(".zip"):
        out, package, engines = Path(argv[1]), Path(argv[2]), [Path(p) for p in argv[3:]]
        files = add_on_files(package)
        files["blender_manifest.toml"] = manifest_text([engine.name for engine in engines]).encode()
        for engine in engines:
            files[f"wheels/{engine.name}"] = engine.read_bytes()
        out.parent.mkdir(parents=True, exist_ok=True)
        partial = out.with_suffix(".zip.partial")
        with zipfile.ZipFile(partial, "w", zipfile.ZIP_DEFLATED) as archive:
            for name in sorted(files):
                archive.writestr(name, files[name])
        os.replace(partial, out)
        print(f"built {out} ({out.stat().st_size // 1024} KiB): {', '.join(engine.name for engine in engines)}")
        return 0
    sys.exit(__doc__)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
