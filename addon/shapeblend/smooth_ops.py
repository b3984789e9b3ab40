"""The smooth interpolator in Blender (Ohbuchi et al. 2001, seed 002): the chain of key shapes,
their landmark vertex groups and sharp edges, one engine call, the result object on the shared mesh."""
from __future__ import annotations

import bpy
import numpy as np

from . import mesh_io, shape_keys
from ._core import Error, InvalidInputError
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
        similarity_threshold=operator.similarity_threshold, layers=operator.layers,
        surface_smoothness=operator.surface_smoothness, detail_transfer=operator.detail_transfer,
        landmarks=[[m.get(name, -1) for m in marks] for name in names] or None,
        sharp_edges=[sharp_edges(read.mesh) for read in reads] if operator.use_sharp_edges else None,
        warp=warp, fill_holes=operator.fill_holes), names


def execute_smooth(operator, context, result_collection=None) -> tuple[set, object]:
    """SHAPEBLEND_OT_morph.execute for method SMOOTH: returns ({'FINISHED'}, the result object) or
    ({'CANCELLED'}, None) after reporting why."""
    wm = context.window_manager
    wm.progress_begin(0, 100)
    reads = []
    try:
        chain = pick_chain(context, operator.source, operator.target, operator.targets)
        for model in chain:
            reads.append(mesh_io.read_model(context, model, operator.part_source, operator.use_modifiers))
        keywords, landmarks = smooth_keywords(operator, reads)
        sequence = morph(reads[0].shape, [read.shape for read in reads[1:]], method="smooth",
                         progress=lambda fraction, _stage: wm.progress_update(int(100 * fraction)) or True, **keywords)
        name = "_to_".join(model.name for model in chain)
        ob = shape_keys.write_recombined_object(
            context, sequence, reads, name,
            collection=None if result_collection is None else result_collection(context, chain[0]),
            info={"method": 'SMOOTH', "source": chain[0].name, "target": chain[-1].name,
                  "chain": [model.name for model in chain], "landmarks": landmarks,
                  "weights": [float(w) for w in sequence.weights]})
    except Error as error:
        operator.report({'ERROR'}, str(error))
        return {'CANCELLED'}, None
    finally:
        for read in reads:
            bpy.data.meshes.remove(read.mesh)
        wm.progress_end()
    report = sequence.report
    operator.report({'INFO'}, f"Smooth morph {' → '.join(m.name for m in chain)}: {len(sequence.weights)} keys on "
                              f"{report['shared_vertices']} shared vertices, {len(landmarks)} landmark(s), "
                              f"{report['sharp_edges']} sharp edges kept, engine {report['timings_ms']['total']:.0f} ms")
    return {'FINISHED'}, ob
