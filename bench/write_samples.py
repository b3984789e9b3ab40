"""Writes the built-in sample pair (addon/shapeblend/samples.py: plane_pair()) as OBJ files.

    python3 bench/write_samples.py OUT_FOLDER

OUT_FOLDER/light_plane.obj (7 parts) and OUT_FOLDER/airliner.obj (11 parts), one `o` group
per part, which the engine benchmark reads with read_mesh_file; and the spherical blend's
scaling pairs OUT_FOLDER/blob_N.obj and box_N.obj (samples.blob() and a subdivided box of
about N vertices, N = 1k ... 100k). samples.py needs only numpy,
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


#: Vertex counts of the scaling pairs (bench_spherical's and bench_correspondence's Scaling/ cases).
SCALING_VERTICES = (1000, 4000, 16000, 25000, 64000, 100000)


def main(out: str) -> None:
    os.makedirs(out, exist_ok=True)
    samples = load_samples()
    source, target = samples.plane_pair()
    meshes = [(source, "light_plane"), (target, "airliner")]
    for n in SCALING_VERTICES:
        rings = max(4, round((n / 2) ** 0.5))                 # blob: 2 r (r - 1) + 2 vertices
        cuts = max(1, round(((n - 2) / 6) ** 0.5))            # box: 6 c² + 2 vertices
        meshes += [(samples.blob(2 * rings, rings), f"blob_{n}"), (samples.box(subdivisions=cuts), f"box_{n}")]
    for mesh, name in meshes:
        path = os.path.join(out, name + ".obj")
        partial = path + ".part"
        mesh.to_obj(partial)
        os.replace(partial, path)  # never leave a half-written file for the benchmark to read
        print(f"{path}: {len(mesh.vertices)} vertices, {mesh.num_faces} faces, {mesh.num_parts} parts")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(f"usage: {sys.argv[0]} OUT_FOLDER")
    main(sys.argv[1])
