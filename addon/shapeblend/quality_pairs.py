"""The failure-mode pairs of issues 12 and 13, generated (no files needed), for the quality benchmark and
its tests. Each is one call:

    a, b = quality_pairs.single_body_plane_pair()   # (a) one body part against fuselage / wing / tail / engine parts
    a, b = quality_pairs.two_scales_pair()          # (b) 1.2 against 20 units
    a, b = quality_pairs.many_part_pair()           # (c) two light twins of many small touching parts
    a, b = quality_pairs.upright_quadruped_pair()   # (d) an upright character against a quadruped, Z up, tilted
    a = quality_pairs.quadruped(leg_swing=20)       # (e) closed genus-0 one-piece creatures with pose parameters
    copy = quality_pairs.reposed_copy("quadruped")  # (e) re-posed, remeshed copy with ground-truth correspondence

Every result is a samples.SampleMesh (`.to_shape()` makes the engine's input). The aircraft follow the
samples' conventions (Y up, nose towards +X); the creatures stand on z = 0 with Z up and face +X,
about 2 units tall or long. Creatures are smooth unions of capsules along a skeleton, meshed by CGAL's
Mesh_3 (shapeblend._core.mesh_capsule_union): closed, manifold, genus 0, deterministic for a seed.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np

from . import samples
from .samples import SampleMesh

__all__ = [
    "Bone", "Skeleton", "quadruped_skeleton", "biped_skeleton", "hand_skeleton", "quadruped", "biped", "hand",
    "creature", "BENT_POSES", "ReposedCopy", "reposed_copy", "single_body_plane_pair", "two_scales_pair", "many_part_pair",
    "segmented_twin", "upright_quadruped_pair", "limb_pairs",
]


# --------------------------------------------------------------------------- skeletons and poses

@dataclass(frozen=True)
class Bone:
    """A capsule from head to tail with radii at both ends; parent: index of the bone it hangs from (-1 none).
    A pose turns the bone (and everything below it) about its head."""
    name: str
    parent: int
    head: tuple
    tail: tuple
    head_radius: float
    tail_radius: float


@dataclass(frozen=True)
class Skeleton:
    """Bones in parent-before-child order and the smooth-union radius of their surface."""
    bones: tuple
    blend: float = 0.05

    def transforms(self, rotations: dict) -> list:
        """Rigid transforms (R (3, 3), t (3,)) per bone, x -> R x + t, for rotations {bone name: (axis, degrees)}
        about each bone's own head, composed down the hierarchy (forward kinematics)."""
        result = []
        for bone in self.bones:
            R_own = _rotation(*rotations[bone.name]) if bone.name in rotations else np.eye(3)
            head = np.asarray(bone.head, float)
            R, t = R_own, head - R_own @ head  # about the head in the rest pose
            if bone.parent >= 0:
                Rp, tp = result[bone.parent]
                R, t = Rp @ R, Rp @ t + tp
            result.append((R, t))
        return result

    def capsules(self, rotations: Optional[dict] = None) -> np.ndarray:
        """(B, 8) rows head, tail, head radius, tail radius of the posed bones (the engine's capsules)."""
        transforms = self.transforms(rotations or {})
        rows = []
        for bone, (R, t) in zip(self.bones, transforms):
            rows.append(np.concatenate([R @ np.asarray(bone.head, float) + t, R @ np.asarray(bone.tail, float) + t,
                                        [bone.head_radius, bone.tail_radius]]))
        return np.array(rows)

    def leaves(self) -> list:
        """Indices of the bones no other bone hangs from (limb tips, head, tail)."""
        parents = {b.parent for b in self.bones}
        return [i for i in range(len(self.bones)) if i not in parents]


def _rotation(axis, degrees: float) -> np.ndarray:
    """Rotation matrix about a unit axis (Rodrigues)."""
    a = np.asarray(axis, float)
    a = a / np.linalg.norm(a)
    theta = np.radians(degrees)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(theta) * K + (1 - np.cos(theta)) * K @ K


def quadruped_skeleton() -> Skeleton:
    """Body along +X at hip height 0.75, four legs down to z = 0, neck and head forward-up, a tail."""
    bones = [Bone("body", -1, (-0.6, 0, 0.95), (0.6, 0, 1.0), 0.28, 0.3),
             Bone("neck", 0, (0.6, 0, 1.0), (0.95, 0, 1.35), 0.13, 0.1),
             Bone("head", 1, (0.95, 0, 1.35), (1.3, 0, 1.3), 0.12, 0.07),
             Bone("tail", 0, (-0.6, 0, 1.0), (-1.05, 0, 0.8), 0.07, 0.025)]
    for side, y in (("left", 0.17), ("right", -0.17)):
        for end, x in (("front", 0.42), ("back", -0.42)):
            upper = len(bones)
            bones.append(Bone(f"{end}_{side}_upper", 0, (x, y, 0.8), (x, y, 0.42), 0.1, 0.07))
            bones.append(Bone(f"{end}_{side}_lower", upper, (x, y, 0.42), (x, y, 0.05), 0.07, 0.05))
    return Skeleton(tuple(bones), blend=0.06)


def biped_skeleton() -> Skeleton:
    """An upright character 1.9 tall on z = 0 facing +X: torso, head, arms held out and down, legs apart."""
    bones = [Bone("torso", -1, (0, 0, 1.0), (0, 0, 1.42), 0.17, 0.2),
             Bone("head", 0, (0, 0, 1.58), (0, 0, 1.8), 0.11, 0.12)]
    for side, s in (("left", 1.0), ("right", -1.0)):
        upper = len(bones)
        bones.append(Bone(f"arm_{side}_upper", 0, (0, 0.24 * s, 1.42), (0, 0.5 * s, 1.2), 0.07, 0.055))
        bones.append(Bone(f"arm_{side}_lower", upper, (0, 0.5 * s, 1.2), (0, 0.72 * s, 0.96), 0.055, 0.045))
    for side, s in (("left", 1.0), ("right", -1.0)):
        upper = len(bones)
        bones.append(Bone(f"leg_{side}_upper", 0, (0, 0.12 * s, 1.0), (0, 0.16 * s, 0.52), 0.1, 0.075))
        bones.append(Bone(f"leg_{side}_lower", upper, (0, 0.16 * s, 0.52), (0, 0.19 * s, 0.1), 0.075, 0.055))
        bones.append(Bone(f"foot_{side}", upper + 1, (0, 0.19 * s, 0.1), (0.16, 0.19 * s, 0.05), 0.055, 0.045))
    return Skeleton(tuple(bones), blend=0.05)


def hand_skeleton() -> Skeleton:
    """A hand lying flat: a palm of three capsules along +X, four two-bone fingers along +X, a thumb to +Y
    (the outer fingers and the thumb hang from the palm's sides, so only finger and thumb tips are leaves)."""
    bones = [Bone("palm", -1, (0, 0, 0.1), (0.5, 0, 0.1), 0.14, 0.13),
             Bone("palm_left", 0, (0, 0.13, 0.1), (0.5, 0.17, 0.1), 0.08, 0.07),
             Bone("palm_right", 0, (0, -0.13, 0.1), (0.5, -0.17, 0.1), 0.08, 0.07)]
    for i, (y, palm) in enumerate(((0.2, 1), (0.065, 0), (-0.065, 0), (-0.2, 2))):
        length = (0.32, 0.38, 0.36, 0.28)[i]
        base, mid, tip = np.array([0.58, y, 0.1]), np.array([0.58 + length * 0.55, 1.1 * y, 0.1]), \
            np.array([0.58 + length, 1.2 * y, 0.1])
        first = len(bones)
        bones.append(Bone(f"finger_{i}_base", palm, tuple(base - [0.1, 0, 0]), tuple(mid), 0.05, 0.045))
        bones.append(Bone(f"finger_{i}_tip", first, tuple(mid), tuple(tip), 0.045, 0.04))
    bones.append(Bone("thumb_base", 1, (0.08, 0.2, 0.1), (0.25, 0.4, 0.1), 0.065, 0.055))
    bones.append(Bone("thumb_tip", len(bones) - 1, (0.25, 0.4, 0.1), (0.42, 0.5, 0.1), 0.055, 0.045))
    return Skeleton(tuple(bones), blend=0.035)


def _quadruped_pose(leg_swing: float, knee_bend: float, neck_raise: float, tail_raise: float) -> dict:
    pose = {"neck": ((0, -1, 0), neck_raise), "tail": ((0, 1, 0), tail_raise)}
    for side in ("left", "right"):
        pose[f"front_{side}_upper"] = ((0, -1, 0), leg_swing)   # forward
        pose[f"back_{side}_upper"] = ((0, 1, 0), leg_swing)     # backward
        pose[f"front_{side}_lower"] = ((0, 1, 0), knee_bend)
        pose[f"back_{side}_lower"] = ((0, -1, 0), knee_bend)
    return pose


def _biped_pose(arm_raise: float, elbow_bend: float, leg_spread: float, knee_bend: float) -> dict:
    pose = {}
    for side, s in (("left", 1.0), ("right", -1.0)):
        pose[f"arm_{side}_upper"] = ((s, 0, 0), arm_raise)      # up, about the forward axis
        pose[f"arm_{side}_lower"] = ((0, 0, s), elbow_bend)      # forward
        pose[f"leg_{side}_upper"] = ((s, 0, 0), leg_spread)      # outward
        pose[f"leg_{side}_lower"] = ((0, 1, 0), knee_bend)       # backward
    return pose


def _hand_pose(finger_bend: float, spread: float, thumb_bend: float) -> dict:
    pose = {"thumb_base": ((0, 0, 1), thumb_bend), "thumb_tip": ((0, -1, 0), thumb_bend / 2)}
    for i, side in enumerate((1.5, 0.5, -0.5, -1.5)):
        pose[f"finger_{i}_base"] = ((0, 0, 1), spread * side)
        pose[f"finger_{i}_tip"] = ((0, 1, 0), finger_bend)       # curls down
    return pose


# --------------------------------------------------------------------------- creatures

def creature(skeleton: Skeleton, rotations: Optional[dict] = None, *, edge: float = 0.045, seed: int = 0,
             name: str = "creature") -> SampleMesh:
    """The closed surface of the posed skeleton (CGAL Mesh_3; triangles of about `edge` circumradius)."""
    from . import _core  # the engine: the numpy-only samples module does not need it
    V, T = _core.mesh_capsule_union(skeleton.capsules(rotations), edge_length=float(edge), blend=skeleton.blend,
                                    seed=int(seed))
    return SampleMesh(V, T.reshape(-1), np.arange(len(T) + 1) * 3, np.zeros(len(T)), (name,))


def quadruped(leg_swing: float = 0.0, knee_bend: float = 0.0, neck_raise: float = 0.0, tail_raise: float = 0.0, *,
              edge: float = 0.037, seed: int = 0) -> SampleMesh:
    """Four-legged animal (degrees: legs swung forward/back at the hips, knees bent, neck and tail raised)."""
    return creature(quadruped_skeleton(), _quadruped_pose(leg_swing, knee_bend, neck_raise, tail_raise), edge=edge,
                    seed=seed, name="quadruped")


def biped(arm_raise: float = 0.0, elbow_bend: float = 0.0, leg_spread: float = 0.0, knee_bend: float = 0.0, *,
          edge: float = 0.028, seed: int = 0) -> SampleMesh:
    """Upright character (degrees: arms raised sideways, elbows bent forward, legs spread, knees bent)."""
    return creature(biped_skeleton(), _biped_pose(arm_raise, elbow_bend, leg_spread, knee_bend), edge=edge, seed=seed,
                    name="biped")


def hand(finger_bend: float = 0.0, spread: float = 0.0, thumb_bend: float = 0.0, *, edge: float = 0.023,
         seed: int = 0) -> SampleMesh:
    """Hand-like shape (degrees: fingers curled, fingers spread apart, thumb turned in)."""
    return creature(hand_skeleton(), _hand_pose(finger_bend, spread, thumb_bend), edge=edge, seed=seed, name="hand")


_SKELETONS = {"quadruped": (quadruped_skeleton, _quadruped_pose, 0.037), "biped": (biped_skeleton, _biped_pose, 0.028),
              "hand": (hand_skeleton, _hand_pose, 0.023)}
#: A pose with bent limbs per creature, for reposed_copy (the _*_pose arguments, degrees).
BENT_POSES = {"quadruped": (25.0, 30.0, 25.0, 30.0), "biped": (30.0, 40.0, 10.0, 30.0), "hand": (35.0, 8.0, 25.0)}


@dataclass(frozen=True)
class ReposedCopy:
    """A creature (rest), its re-posed and remeshed copy, and where every point truly corresponds.

    copy_to_rest: (V_copy, 3) the point on the rest surface each copy vertex corresponds to;
    rest_to_copy: (V_rest, 3) where each rest vertex went (the deformed position's closest point on the
    copy's surface); features: {bone name: (rest vertex, true point on the copy (3,))} for every extremity (the
    rest vertex farthest beyond the tip of each leaf bone).
    """
    rest: SampleMesh
    copy: SampleMesh
    copy_to_rest: np.ndarray
    rest_to_copy: np.ndarray
    features: dict


def reposed_copy(kind: str = "quadruped", pose: Optional[tuple] = None, *, edge: Optional[float] = None,
                 edge_scale: float = 0.9, seed: int = 0) -> ReposedCopy:
    """The creature `kind` ("quadruped", "biped", "hand") at rest (meshed at `edge`, default the creature's)
    and a copy with its limbs bent by `pose` (default BENT_POSES[kind]) and another triangulation: the rest
    surface deformed by linear blend skinning (each vertex follows the bones by weights falling off with its
    distance to them), then remeshed by CGAL's isotropic remeshing at `edge_scale` × the rest mesh's mean
    edge length. The ground
    truth is the deformation itself: a copy vertex corresponds to the rest point the deformation carried
    onto it (located in the deformed rest mesh, AABB tree), and a rest vertex to its deformed position's
    closest point on the copy."""
    from . import _core
    if kind not in _SKELETONS:
        raise ValueError(f"kind must be one of {', '.join(_SKELETONS)}, got {kind!r}")
    make_skeleton, make_pose, default_edge = _SKELETONS[kind]
    skeleton = make_skeleton()
    rest = creature(skeleton, None, edge=edge or default_edge, seed=seed, name=kind)
    V, T = rest.vertices, rest.triangles()
    transforms = skeleton.transforms(make_pose(*(pose or BENT_POSES[kind])))
    distance = _bone_distances(skeleton, V)                                       # (V, B)
    weights = np.exp(-(distance - distance.min(axis=1, keepdims=True)) / (0.5 * skeleton.blend))
    weights /= weights.sum(axis=1, keepdims=True)
    deformed = sum(weights[:, [b]] * (V @ R.T + t) for b, (R, t) in enumerate(transforms))
    edges = np.concatenate([T[:, [0, 1]], T[:, [1, 2]], T[:, [2, 0]]])
    mean_edge = float(np.linalg.norm(V[edges[:, 0]] - V[edges[:, 1]], axis=1).mean())
    Vc, Tc = _core.remesh_isotropic(deformed, T.astype(np.int32), edge_scale * mean_edge, iterations=3)
    triangle, barycentric, _ = _core.locate_on_surface(deformed, T.astype(np.int32), Vc)
    copy_to_rest = np.einsum("pk,pkd->pd", barycentric, V[T[triangle]])
    triangle, barycentric, _ = _core.locate_on_surface(Vc, Tc, deformed)  # the deformed rest onto the copy
    rest_to_copy = np.einsum("pk,pkd->pd", barycentric, Vc[Tc[triangle]])
    features = {}
    for b in skeleton.leaves():
        bone = skeleton.bones[b]
        tail, head = np.asarray(bone.tail, float), np.asarray(bone.head, float)
        direction = (tail - head) / np.linalg.norm(tail - head)
        own = np.flatnonzero(distance.argmin(axis=1) == b)
        vertex = int(own[np.argmax((V[own] - tail) @ direction)])
        features[bone.name] = (vertex, rest_to_copy[vertex].copy())
    copy = SampleMesh(Vc, Tc.reshape(-1), np.arange(len(Tc) + 1) * 3, np.zeros(len(Tc)), (f"{kind}_reposed",))
    return ReposedCopy(rest, copy, copy_to_rest, rest_to_copy, features)


def _bone_distances(skeleton: Skeleton, points: np.ndarray) -> np.ndarray:
    """(P, B) distance of each point to each rest bone's capsule surface (negative inside)."""
    result = np.empty((len(points), len(skeleton.bones)))
    for b, bone in enumerate(skeleton.bones):
        a, c = np.asarray(bone.head, float), np.asarray(bone.tail, float)
        t = np.clip((points - a) @ (c - a) / np.dot(c - a, c - a), 0.0, 1.0)
        result[:, b] = np.linalg.norm(points - (a + t[:, None] * (c - a)), axis=1) - \
            ((1 - t) * bone.head_radius + t * bone.tail_radius)
    return result


# --------------------------------------------------------------------------- the pairs

def single_body_plane_pair() -> tuple:
    """(a) The sample light plane whose fuselage, wings, stabilizers and fin are ONE part (the propeller
    another), against the sample airliner split into fuselage, wing, stabilizer, fin, engine and fairing
    parts: parts of different granularity (issue 12 item 1)."""
    light, airliner = samples.plane_pair()
    body = np.where(light.parts == light.part_names.index("propeller"), 1, 0)
    return SampleMesh(light.vertices, light.face_indices, light.face_offsets, body, ("body", "propeller")), airliner


def two_scales_pair(small: float = 1.2, large: float = 20.0) -> tuple:
    """(b) A bumpy ellipsoid `small` units across (bounding-box diagonal) against a box `large` units across:
    models of very different size (issue 12 item 3)."""
    return _scaled(samples.blob(segments=40, rings=20), small), _scaled(samples.box(size=(1.4, 1.0, 0.8), subdivisions=12), large)


def _scaled(mesh: SampleMesh, diagonal: float) -> SampleMesh:
    V = mesh.vertices - (mesh.vertices.min(0) + mesh.vertices.max(0)) / 2
    V = V * (diagonal / np.linalg.norm(V.max(0) - V.min(0)))
    return SampleMesh(V, mesh.face_indices, mesh.face_offsets, mesh.parts, mesh.part_names)


def upright_quadruped_pair(**edges) -> tuple:
    """(d) An upright character against a quadruped holding its neck raised by 35°, both Z up: the
    quadruped's principal axes lean, so a PCA placement tilts it (the tilted-end case, issue 12 item 4).
    `edges`: biped=…, quadruped=… edge lengths (default: the creatures')."""
    return biped(**({"edge": edges["biped"]} if "biped" in edges else {})), \
        quadruped(neck_raise=35.0, **({"edge": edges["quadruped"]} if "quadruped" in edges else {}))


def limb_pairs() -> dict:
    """(e) Closed one-piece creatures whose limbs point in different directions (issue 13 items 1 and 3)."""
    return {"quadruped→biped": (quadruped(), biped()), "hand→quadruped": (hand(), quadruped()),
            "biped→hand": (biped(), hand())}


def many_part_pair() -> tuple:
    """(c) Two light twins of many small touching parts (segmented fuselages, wing panels, nacelles,
    propeller blades, gear): 55 and 72 parts, a recombination of two many-object models (issue 12 item 2)."""
    return (segmented_twin(fuselage=10, panels=8, blades=3, stabilizer_panels=3, name="twin_a"),
            segmented_twin(fuselage=14, panels=12, blades=4, stabilizer_panels=4, length=1.15, span=1.1, name="twin_b"))


def segmented_twin(*, fuselage: int = 6, panels: int = 4, blades: int = 2, stabilizer_panels: int = 1,
                   length: float = 1.0, span: float = 1.0, name: str = "twin") -> SampleMesh:
    """A low-wing light twin (Y up, nose to +X, about 10 m long), every component cut into touching parts:
    the fuselage into `fuselage` segments along X (consecutive segments share a cap), each wing into
    `panels` span-wise panels, each nacelle into three segments, `blades` blades and a hub per propeller,
    stabilizers and fin into `stabilizer_panels` panels each, and three gear legs with wheels."""
    L, S = 5.0 * length, 6.0 * span
    rings, (tail_pole, nose_pole), top_y = samples._body_rings([
        (-L, 0.55, 0.55, 0.0, 2.2), (-0.8 * L, 0.75, 0.35, 0.12, 2.2), (-0.3 * L, 1.05, -0.3, 0.5, 2.6),
        (0.2 * L, 1.1, -0.45, 0.6, 2.8), (0.6 * L, 0.7, -0.35, 0.5, 2.5), (L, 0.2, 0.2, 0.0, 2.0)],
        n_around=24, n_stations=6 * fuselage + 1, cluster=0.6)
    parts, names = [], []

    def add(mesh, part_name):
        parts.append(mesh)
        names.append(part_name)

    cut = np.linspace(0, len(rings) - 1, fuselage + 1).round().astype(int)
    for i in range(fuselage):
        piece = rings[cut[i]:cut[i + 1] + 1]
        add(samples.loft(piece, start=tail_pole if i == 0 else None, end=nose_pole if i == fuselage - 1 else None),
            f"fuselage_{i}")
    wing = dict(le_root=(0.15 * L, -0.2, 0.3), le_tip=(0.05 * L, 0.05, S), chord=(1.5, 0.9), thick=(0.15, 0.11),
                camber=0.02)
    tail = dict(le_root=(-0.8 * L, 0.55, 0.05), le_tip=(-0.9 * L, 0.6, 1.8 * span), chord=(0.8, 0.5), thick=(0.1, 0.09))
    fin = dict(le_root=(-0.7 * L, 0.7, 0.0), le_tip=(-0.92 * L, 1.9, 0.0), chord=(1.1, 0.6), thick=(0.1, 0.09),
               vertical=True)
    for side in (1.0, -1.0):
        tag = "right" if side > 0 else "left"
        for i, part in enumerate(_panels(wing, panels, 24, side)):
            add(part, f"wing_{tag}_{i}")
        for i, part in enumerate(_panels(tail, stabilizer_panels, 18, side)):
            add(part, f"stabilizer_{tag}_{i}")
        z = side * 0.38 * S
        x_front = wing["le_root"][0] + 0.9
        for i, (x0, x1, r0, r1) in enumerate(((x_front + 0.3, x_front, 0.05, 0.32), (x_front, x_front - 1.5, 0.32, 0.34),
                                               (x_front - 1.5, x_front - 2.6, 0.34, 0.12))):
            add(_frustum((x0, -0.15, z), (x1, -0.15, z), r0, r1), f"nacelle_{tag}_{i}")
        hub = np.array([x_front + 0.42, -0.15, z])
        add(_frustum(hub + [-0.12, 0, 0], hub + [0.08, 0, 0], 0.1, 0.04), f"hub_{tag}")
        for k in range(blades):
            angle = 2 * np.pi * k / blades
            direction = np.array([0.0, np.cos(angle), np.sin(angle)])
            add(_blade(hub, direction, 0.9), f"blade_{tag}_{k}")
        add(_frustum((x_front - 0.6, -0.45, z), (x_front - 0.6, -1.1, z), 0.05, 0.05), f"gear_{tag}")
        add(samples.cylinder((x_front - 0.6, -1.2, z), 0.18, 0.12, segments=16, axis=2), f"wheel_{tag}")
    for i, part in enumerate(_panels(fin, stabilizer_panels, 18, 1.0)):
        add(part, f"fin_{i}")
    add(_frustum((0.7 * L, -0.3, 0), (0.7 * L, -1.05, 0), 0.045, 0.045), "gear_nose")
    add(samples.cylinder((0.7 * L, -1.15, 0), 0.14, 0.1, segments=16, axis=2), "wheel_nose")
    mesh = samples.combine(*parts, names=names)
    return SampleMesh(mesh.vertices, mesh.face_indices, mesh.face_offsets, mesh.parts, mesh.part_names)


def _panels(spec: dict, count: int, n_chord: int, side: float) -> list:
    """A lifting surface cut span-wise into `count` touching panels (root to tip), mirrored to -Z for side < 0."""
    cuts = np.linspace(0.0, 1.0, count + 1)
    result = []
    for s0, s1 in zip(cuts[:-1], cuts[1:]):
        part = dict(spec)
        le0, c0, t0 = samples._section(spec, s0)
        le1, c1, t1 = samples._section(spec, s1)
        part.update(le_root=tuple(le0), le_tip=tuple(le1), chord=(c0, c1), thick=(t0, t1))
        mesh = samples._surface(part, n_chord, 3, "panel")
        result.append(mesh if side > 0 else samples._mirror_z(mesh, "panel"))
    return result


def _frustum(a, b, ra: float, rb: float, segments: int = 16) -> SampleMesh:
    """A closed cone frustum from a (radius ra) to b (radius rb), n-gon caps."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    axis = (b - a) / np.linalg.norm(b - a)
    u = np.cross(axis, [0.0, 0.0, 1.0] if abs(axis[2]) < 0.9 else [1.0, 0.0, 0.0])
    u /= np.linalg.norm(u)
    v = np.cross(axis, u)
    co, si = samples._ring_cos_sin(segments)
    rings = np.stack([centre + r * (co[:, None] * u + si[:, None] * v) for centre, r in ((a, ra), (b, rb))])
    return samples.loft(rings)


def _blade(hub: np.ndarray, direction: np.ndarray, length: float) -> SampleMesh:
    """A flat propeller blade from the hub outwards along `direction` (in the YZ plane), closed."""
    width = np.cross(direction, [1.0, 0.0, 0.0])
    sections = []
    for s in np.linspace(0.05, 1.0, 5):
        centre = hub + direction * (s * length)
        chord, thick = 0.12 * (1.2 - 0.6 * s), 0.03
        sections.append([centre + [thick, 0, 0] + chord * width, centre + [thick, 0, 0] - chord * width,
                         centre - [thick, 0, 0] - chord * width, centre - [thick, 0, 0] + chord * width])
    return samples.loft(np.array(sections))
