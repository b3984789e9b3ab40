"""Writes the built-in sample pair (addon/shapeblend/samples.py: plane_pair()) as OBJ files.

    python3 bench/write_samples.py OUT_FOLDER

OUT_FOLDER/light_plane.obj (7 parts) and OUT_FOLDER/airliner.obj (11 parts), one `o` group
per part, which the engine benchmark reads with read_mesh_file. samples.py needs only numpy,
so it is loaded by file path: the compiled engine (shapeblend._core) is not needed here.
"""
import importlib.util
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
SAMPLES = os.path.join(HERE, os.pardir, "addon", "shapeblend", "samples.py")


def load_samples():
    spec = importlib.util.spec_from_file_location("shapeblend_samples", SAMPLES)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look the module up while the class is built
    spec.loader.exec_module(module)
    return module


def main(out: str) -> None:
    os.makedirs(out, exist_ok=True)
    source, target = load_samples().plane_pair()
    for mesh, name in ((source, "light_plane"), (target, "airliner")):
        path = os.path.join(out, name + ".obj")
        partial = path + ".part"
        mesh.to_obj(partial)
        os.replace(partial, path)  # never leave a half-written file for the benchmark to read
        print(f"{path}: {len(mesh.vertices)} vertices, {mesh.num_faces} faces, {mesh.num_parts} parts")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(f"usage: {sys.argv[0]} OUT_FOLDER")
    main(sys.argv[1])
