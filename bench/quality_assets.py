"""Real models for the quality benchmark (never for tests): ../shared/data, and what users bring that it
lacks, fetched from Debian and cached under build/assets:

- libcgal-demo's data.tar.gz (closed meshes: armadillo, bull, diplodocus, elephant, lion, …), OFF files;
- flightgear-data-ai's AI aircraft (AC3D .ac files, one object per modelled part; the source of
  ../shared/data/planes), converted here to OBJ: world transforms applied (loc and rot down the object
  tree), one part per object, Y up turned to Z up.

`apt-get download` needs no root; when a package cannot be fetched (no network, no apt-get) the
functions return None with a note, and the benchmark skips those cases.
"""
from __future__ import annotations

import shutil
import subprocess
import tarfile
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
ASSETS = ROOT / "build" / "assets"
#: flightgear-data-ai installs its aircraft here (inside the package's file tree)
FLIGHTGEAR_AIRCRAFT = "usr/share/games/flightgear/AI/Aircraft"
notes: list = []  # why cases were skipped, printed by the benchmark


def shared_data() -> Path | None:
    """../shared/data next to the repository (or $SHAPEBLEND_DATA), or None."""
    import os
    folder = Path(os.environ.get("SHAPEBLEND_DATA", ROOT.parent.parent / "shared" / "data"))
    if not (folder / "planes").is_dir():
        folder = ROOT.parent / "shared" / "data"
    if (folder / "planes").is_dir() and (folder / "organic").is_dir():
        return folder
    _note(f"../shared/data not found ({folder}): its cases are skipped (set SHAPEBLEND_DATA)")
    return None


def _note(text: str) -> None:
    if text not in notes:
        notes.append(text)


def _package(name: str) -> Path | None:
    """The .deb of Debian package `name` in build/assets/debs, downloaded once (apt-get download)."""
    folder = ASSETS / "debs"
    found = sorted(folder.glob(f"{name}_*.deb"))
    if found:
        return found[-1]
    if shutil.which("apt-get") is None:
        _note(f"apt-get is not available: {name} cannot be fetched, its cases are skipped")
        return None
    folder.mkdir(parents=True, exist_ok=True)
    run = subprocess.run(["apt-get", "download", name], cwd=folder, capture_output=True, text=True)
    found = sorted(folder.glob(f"{name}_*.deb"))
    if run.returncode != 0 or not found:
        _note(f"`apt-get download {name}` failed ({(run.stderr or run.stdout).strip().splitlines()[-1:]}): "
              "its cases are skipped")
        return None
    return found[-1]


def _extract(deb: Path, members: list, into: Path) -> list:
    """Extracts the package files `members` (paths inside the package, without ./) into `into` in one streamed
    pass over the package (dpkg-deb --fsys-tarfile); returns the paths written."""
    into.mkdir(parents=True, exist_ok=True)
    wanted, written = set(members), []
    with subprocess.Popen(["dpkg-deb", "--fsys-tarfile", str(deb)], stdout=subprocess.PIPE) as dpkg:
        with tarfile.open(fileobj=dpkg.stdout, mode="r|") as archive:
            for info in archive:
                name = info.name[2:] if info.name.startswith("./") else info.name
                if name in wanted and info.isfile():
                    target = into / Path(name).name
                    with archive.extractfile(info) as source, open(target, "wb") as out:
                        shutil.copyfileobj(source, out)
                    written.append(target)
        dpkg.stdout.close()
    return written


#: The libcgal-demo meshes the benchmark uses (fetched together, once).
CGAL_MESHES = ("bull", "triceratops", "bear", "dino", "armadillo", "diplodocus")
#: The flightgear-data-ai models the benchmark uses, under AI/Aircraft (fetched together, once).
FLIGHTGEAR_MODELS = ("A320/Models/A320.ac", "767/Models/767.ac", "c310u3a/Models/c310u3a.ac",
                     "Cessna-421-Golden-Eagle/Models/c421.ac")


def cgal_mesh(name: str) -> Path | None:
    """build/assets/cgal/<name>.off from libcgal-demo's data.tar.gz (data/meshes/<name>.off), or None."""
    folder = ASSETS / "cgal"
    path = folder / f"{name}.off"
    if path.exists():
        return path
    deb = _package("libcgal-demo")
    if deb is None:
        return None
    wanted = {f"data/meshes/{n}.off" for n in {*CGAL_MESHES, name}}
    with tempfile.TemporaryDirectory() as temporary:
        # libcgal-demo's doc folder is a link to libcgal-dev's, which holds the archive
        _extract(deb, ["usr/share/doc/libcgal-dev/data.tar.gz"], Path(temporary))
        with tarfile.open(Path(temporary) / "data.tar.gz") as data:
            folder.mkdir(parents=True, exist_ok=True)
            for member in data.getmembers():
                if member.name in wanted and member.isfile():
                    with data.extractfile(member) as source, open(folder / Path(member.name).name, "wb") as out:
                        shutil.copyfileobj(source, out)
    if not path.exists():
        _note(f"libcgal-demo has no data/meshes/{name}.off: its cases are skipped")
        return None
    return path


def flightgear_model(model: str) -> Path | None:
    """build/assets/flightgear/<stem>.obj converted from flightgear-data-ai's AI/Aircraft/<model> (an .ac
    path such as "c310u3a/Models/c310u3a.ac"), or None."""
    folder = ASSETS / "flightgear"
    path = folder / (Path(model).stem + ".obj")
    if path.exists():
        return path
    deb = _package("flightgear-data-ai")
    if deb is None:
        return None
    missing = [m for m in dict.fromkeys((*FLIGHTGEAR_MODELS, model)) if not (folder / (Path(m).stem + ".obj")).exists()]
    with tempfile.TemporaryDirectory() as temporary:
        written = {p.name for p in _extract(deb, [f"{FLIGHTGEAR_AIRCRAFT}/{m}" for m in missing], Path(temporary))}
        folder.mkdir(parents=True, exist_ok=True)
        for m in missing:
            if Path(m).name in written:
                write_obj(folder / (Path(m).stem + ".obj"), read_ac3d(Path(temporary) / Path(m).name))
    if not path.exists():
        _note(f"flightgear-data-ai has no AI/Aircraft/{model}: its cases are skipped")
        return None
    return path


# ---- AC3D -----------------------------------------------------------------------------------------

#: Y up (AC3D, FlightGear) to Z up: +90° about X, (x, y, z) -> (x, -z, y).
Y_UP_TO_Z_UP = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])


def read_ac3d(path: Path) -> list:
    """The polygon objects of an AC3D file as (name, vertices (n, 3) world, Z up, polygons [index lists]).

    Each object's vertices are in its parent's frame moved by `loc` and turned by `rot` (a row-major 3×3
    applied to row vectors, p' = p·rot + loc, as OpenSceneGraph's AC3D reader does), down the object tree.
    Only polygon surfaces (SURF type 0) with three or more corners are kept; lines are dropped."""
    tokens = _Lines(Path(path).read_text(encoding="latin-1").splitlines())
    header = tokens.next()
    if not header.startswith("AC3D"):
        raise ValueError(f"{path} is not an AC3D file (first line {header[:20]!r})")
    objects: list = []
    while not tokens.done():
        line = tokens.next()
        if line.startswith("OBJECT"):
            _read_object(tokens, np.eye(3), np.zeros(3), objects)
    return objects


class _Lines:
    def __init__(self, lines):
        self.lines, self.i = lines, 0

    def done(self) -> bool:
        return self.i >= len(self.lines)

    def next(self) -> str:
        line = self.lines[self.i].strip()
        self.i += 1
        return line


def _read_object(tokens: _Lines, parent_rot: np.ndarray, parent_loc: np.ndarray, objects: list) -> None:
    name, rot, loc, vertices, polygons = "object", np.eye(3), np.zeros(3), np.zeros((0, 3)), []
    while True:
        line = tokens.next()
        key, _, rest = line.partition(" ")
        if key == "name":
            name = rest.strip().strip('"')
        elif key == "data":
            length, text = int(rest), 0
            while text < length:  # the string may run over several lines
                text += len(tokens.next()) + 1
        elif key == "rot":
            rot = np.array(rest.split(), dtype=float).reshape(3, 3)
        elif key == "loc":
            loc = np.array(rest.split(), dtype=float)
        elif key == "numvert":
            vertices = np.array([tokens.next().split()[:3] for _ in range(int(rest))], dtype=float).reshape(-1, 3)
        elif key == "numsurf":
            for _ in range(int(rest)):
                polygons += _read_surface(tokens)
        elif key == "kids":
            world_rot, world_loc = rot @ parent_rot, loc @ parent_rot + parent_loc
            if len(vertices) and polygons:
                objects.append((name, (vertices @ world_rot + world_loc) @ Y_UP_TO_Z_UP.T, polygons))
            for _ in range(int(rest)):
                while not tokens.next().startswith("OBJECT"):
                    pass
                _read_object(tokens, world_rot, world_loc, objects)
            return
        # texture, texrep, texoff, crease, url, subdiv, hidden, locked, folded: not geometry


def _read_surface(tokens: _Lines) -> list:
    flags = 0
    while True:
        key, _, rest = tokens.next().partition(" ")
        if key == "SURF":
            flags = int(rest, 16)
        elif key == "refs":
            refs = [int(tokens.next().split()[0]) for _ in range(int(rest))]
            return [refs] if flags & 0xF == 0 and len(refs) >= 3 else []
        # mat: the material


def write_obj(path: Path, objects: list) -> None:
    """A Wavefront OBJ file with one `o` group per object (names made unique)."""
    lines, base, seen = [], 1, {}
    for name, vertices, polygons in objects:
        count = seen.get(name, 0)
        seen[name] = count + 1
        unique = name if count == 0 else f"{name}.{count}"
        lines.append("o " + unique.replace(" ", "_"))
        lines += ["v %.7g %.7g %.7g" % tuple(v) for v in vertices]
        lines += ["f " + " ".join(str(base + i) for i in polygon) for polygon in polygons]
        base += len(vertices)
    Path(path).write_text("\n".join(lines) + "\n")
