"""The smooth interpolator in Blender (Ohbuchi et al. 2001, seed 002): the chain of key shapes,
their landmark vertex groups and sharp edges, one engine call, the result object on the shared mesh."""
from __future__ import annotations

import bpy
import numpy as np

from . import live_preview, mesh_io, shape_keys
from ._core import Error, InvalidInputError
from .jobs import Work
from .morph import morph
from .recombine_ops import pick_chain

#: Vertex groups named LANDMARK_PREFIX + name mark a landmark: the same name on several key shapes
#: pairs their vertices (the group's most strongly weighted vertex, the lowest index on ties).
LANDMARK_PREFIX = "landmark."


def landmark_vertices(read) -> dict[str, int]:
    """{name: vertex of read.shape} of the model's landmark vertex groups (single-object models)."""
    groups = [(g.index, g.name[len(LANDMARK_PREFIX):]) for ob in read.model.objects[:1] for g in ob.vertex_groups
              if g.name.startswith(LANDMARK_PREFIX)]
    if not groups:
        return {}
    if len(read.model.objects) > 1:
        raise InvalidInputError(f"'{read.model.name}' is made of {len(read.model.objects)} objects; landmark vertex "
                                "groups are read from single-object key shapes (join the objects first)")
    wanted = dict(groups)
    best: dict[str, tuple[float, int]] = {}
    for v in read.mesh.vertices:
        for g in v.groups:
            name = wanted.get(g.group)
            if name is not None and g.weight > 0 and (name not in best or g.weight > best[name][0]):
                best[name] = (g.weight, v.index)
    return {name: vertex for name, (_weight, vertex) in best.items()}


def sharp_edges(mesh) -> np.ndarray:
    """(E, 2) vertex pairs of the edges marked sharp: the "sharp_edge" attribute (Blender 4.0+) or the
    edge flag (3.x)."""
    count = len(mesh.edges)
    flags = np.zeros(count, dtype=bool)
    attribute = mesh.attributes.get("sharp_edge")
    if attribute is not None:
        attribute.data.foreach_get("value", flags)
    elif count:
        mesh.edges.foreach_get("use_edge_sharp", flags)
    vertices = np.empty(2 * count, dtype=np.int32)
    mesh.edges.foreach_get("vertices", vertices)
    return vertices.reshape(-1, 2)[flags].astype(np.int64)


def smooth_keywords(operator, reads: list) -> tuple[dict, list]:
    """morph(method="smooth")'s keywords for the operator's settings and the key shapes' marks, and the
    names of the landmarks found on two or more of them."""
    marks = [landmark_vertices(read) for read in reads]
    names = sorted({name for m in marks for name in m if sum(name in other for other in marks) >= 2})
    warp = None
    if operator.transition == 'SWEEP':
        sign, axis = operator.sweep_axis[0], operator.sweep_axis[1].lower()
        warp = ("sweep", axis, operator.sweep_strength if sign == '+' else -operator.sweep_strength)
    return dict(
        key_count=operator.key_count, alignment=operator.alignment.lower(),
        placement=operator.placement.lower(), size=operator.size.lower(),
        similarity_threshold=operator.similarity_threshold, layers=operator.layers, matching=operator.matching.lower(),
        pairs=mesh_io.part_pairs_named(reads[0], reads[1], operator.part_pairs) if len(reads) == 2 else None,
        surface_smoothness=operator.surface_smoothness, detail_transfer=operator.detail_transfer,
        landmarks=[[m.get(name, -1) for m in marks] for name in names] or None,
        sharp_edges=[sharp_edges(read.mesh) for read in reads] if operator.use_sharp_edges else None,
        warp=warp, **({"topology": "source"} if operator.topology == 'SOURCE' else {"fill_holes": operator.fill_holes})), names


def prepare_smooth(operator, context, result_collection=None) -> Work:
    """SHAPEBLEND_OT_morph.prepare for method SMOOTH: the key shapes read with their landmarks and sharp
    edges here, the engine on the worker, the result object on the shared mesh at the end."""
    chain = pick_chain(context, operator.source, operator.target, operator.targets)
    reads = []

    def release():
        for read in reads:
            if read.mesh.users == 0:
                bpy.data.meshes.remove(read.mesh)
        reads.clear()
    try:
        for model in chain:
            reads.append(mesh_io.read_model(context, model, operator.part_source, operator.use_modifiers))
        keywords, landmarks = smooth_keywords(operator, reads)
    except BaseException:
        release()
        raise
    names = [model.name for model in chain]
    collection = None if result_collection is None else result_collection(context, chain[0])
    live = operator.live_preview
    shapes = [read.shape for read in reads]

    def compute(progress):
        return morph(shapes[0], shapes[1:], method="smooth", progress=progress, **keywords)

    source_topology = operator.topology == 'SOURCE'

    def finish(sequence):
        try:  # the source topology: the source's mesh (refined faces in its polygons), its vertex groups carried
            ob = shape_keys.write_recombined_object(
                context, sequence, reads[:1] if source_topology else reads, "_to_".join(names), collection=collection,
                info={"method": 'SMOOTH', "source": names[0], "target": names[-1], "chain": names,
                      "landmarks": landmarks, "weights": [float(w) for w in sequence.weights]})
            if source_topology:
                shape_keys.carry_vertex_groups(ob, sequence, reads[0])
            if live:
                live_preview.attach(ob, sequence.plan)
        except Error as error:
            operator.report({'ERROR'}, str(error))
            return {'CANCELLED'}
        finally:
            release()
        operator._finish(context, ob)
        report = sequence.report
        mesh = (f"the source's mesh ({report['shared_vertices']} vertices), w=1 within "
                f"{100 * report['hausdorff']:.2g} % of the target's size" if source_topology
                else f"{report['shared_vertices']} shared vertices")
        operator.report({'INFO'}, f"Smooth morph {' → '.join(names)}: {len(sequence.weights)} keys on "
                                  f"{mesh}, {len(landmarks)} landmark(s), "
                                  f"{report['sharp_edges']} sharp edges kept, engine "
                                  f"{report['timings_ms']['total']:.0f} ms")
        return {'FINISHED'}

    return Work(f"Smooth morph of {' → '.join(names)}", compute, finish, release)
