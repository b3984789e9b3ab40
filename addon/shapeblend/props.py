"""Settings of a morph and of the shape analysis: one definition shared by each operator and the
panel's PropertyGroup, plus the analysis browsing state (analysed models and their hierarchy nodes)."""
from __future__ import annotations

import bpy

from .mesh_io import PART_SOURCES

METHOD_ITEMS = (
    ('VERTEX_BLEND', "Vertex Blend",
     "Fast: the source's own mesh (UVs, materials) bends into the target's shape, part by matching part; "
     "parts without a counterpart stay as they are"),
    ('RECOMBINE', "Recombine",
     "Matching parts swap one by one (the largest mid-way), parts that touched keep touching; the result holds the "
     "parts of every model. Uses the Analysis settings below (analysed once, then kept in the file)"),
    ('SPHERICAL', "Spherical",
     "Keeps the detail of both models: each pair of matching closed parts is re-meshed so that one surface carries "
     "both, with both models' UVs; parts without a counterpart appear or vanish half-way"),
    ('SMOOTH', "Smooth",
     "A smooth flow through two or more closed models (source, target, further targets) on one mesh; vertex groups "
     "named 'landmark.<name>' pin features together, edges marked sharp stay sharp, a sweep runs the change along "
     "an axis"),
    ('CONTOUR', "Contour",
     "Curve and Text objects (letters, logos, outlines): their filled 2D shapes blend, and holes and pieces may "
     "appear, split, join or vanish; further targets in the middle guide such changes (seed 002 §2.1)"),
)
TRANSITION_ITEMS = (
    ('UNIFORM', "Uniform", "Every part of the model changes at the same pace"),
    ('SWEEP', "Sweep", "The change sweeps along an axis: one end of the model runs ahead, the other behind"),
)
SWEEP_AXIS_ITEMS = tuple((axis, axis, f"The change starts at the {'low' if axis[0] == '+' else 'high'} "
                                      f"{axis[1]} end (world) and sweeps towards the other")
                         for axis in ("+X", "-X", "+Y", "-Y", "+Z", "-Z"))
ORDER_ITEMS = (
    ('CENTRED_BY_SIZE', "Largest in the Middle",
     "The largest parts swap in the middle of the morph, smaller ones towards both ends"),
    ('LARGEST_FIRST', "Largest First", "The largest matched parts swap first"),
    ('SMALLEST_FIRST', "Smallest First", "The smallest matched parts swap first"),
    ('MATCHING', "Hierarchy Order", "In the order of the matched part hierarchy"),
    ('BOTTOM_UP', "Bottom Up", "The lowest parts (world Z) swap first"),
)
TOPOLOGY_ITEMS = (
    ('COMBINED', "Both Meshes",
     "A new mesh that carries the detail of both models (their UVs too); it can be many times larger than either"),
    ('SOURCE', "Source Mesh",
     "The source's own mesh (its vertex order, UVs, materials, vertex groups) takes on the target's shape, with "
     "points added only where it is too coarse to follow the target; tips of limbs, head and tail meet their "
     "counterparts, and vertex groups named 'landmark.<name>' on both models pin those points together"),
)
ALIGNMENT_ITEMS = (
    ('PCA', "Principal Axes", "Bring the target onto the source: centres, sizes and main directions lined up (it "
                              "never turns by more than 45°)"),
    ('CENTRES', "Centres", "Match centres and sizes, keep both orientations"),
    ('WORLD', "World", "Leave the target where it stands in the world"),
)
PLACEMENT_ITEMS = (
    ('UPRIGHT', "Upright", "The target keeps its up direction (+Z): it is only turned about the vertical axis to "
                           "face the way the source faces"),
    ('PCA', "Principal Axes", "The target is turned the whole way the alignment found (up to 45°), which may tilt "
                              "it, e.g. a standing figure leaned over to match a four-legged one"),
)
MATCHING_ITEMS = (
    ('GROUPS', "Groups", "A part may pair with a group of parts of the other model (a one-piece body with the "
                         "fuselage, wing and tail objects of the other) where the group covers it better than one "
                         "part does"),
    ('ONE_TO_ONE', "One to One", "Each part pairs with at most one part (seed 000 §4's rule)"),
)
SIZE_ITEMS = (
    ('SHAPE', "Even", "The shape changes at an even pace and the size grows or shrinks steadily (by the same factor "
                      "per step), so a small and a large model morph evenly"),
    ('WORLD', "World", "Positions are blended as they are: with models of very different sizes the larger one's "
                       "shape takes over early in the morph"),
)


#: Methods whose target may be a chain of models (the operator's `targets`, the panel's target list).
CHAIN_METHODS = {'RECOMBINE', 'SMOOTH', 'CONTOUR'}
_PLACING = ("alignment", "placement", "size")
_PAIR_SETTINGS = ("method", "key_count", "part_source", *_PLACING, "similarity_threshold", "matching",
                  "part_pairs", "use_modifiers", "relink", "blend_parts")
#: The settings each method uses, in the order the panel and the redo panel show them (the others are not
#: passed to shapeblend.morph: it refuses options of other methods).
METHOD_SETTINGS = {
    'VERTEX_BLEND': _PAIR_SETTINGS,
    'SPHERICAL': _PAIR_SETTINGS + ("topology", "fill_holes", "vertex_blend_fallback"),
    'RECOMBINE': ("method", "key_count", *_PLACING, "order", "symmetric_switch", "enforce_contacts", "brush",
                  "live_preview"),
    'SMOOTH': ("method", "key_count", "part_source", *_PLACING, "similarity_threshold", "matching", "part_pairs",
               "use_modifiers", "layers", "surface_smoothness", "detail_transfer", "use_sharp_edges", "topology",
               "fill_holes", "transition", "live_preview"),
    'CONTOUR': ("method", "key_count", "contour_subdivision", "sharp_angle", "transition", "live_preview"),
}


def shown_options(settings, method: str = "") -> tuple:
    """The settings to show for `settings` (the operator or the panel's PropertyGroup): its method's (or
    `method`'s), the sweep's when the transition sweeps, and Animate."""
    method = method or settings.method
    names = METHOD_SETTINGS[method]
    if method in {'SPHERICAL', 'SMOOTH'} and settings.topology == 'SOURCE':
        names = tuple(name for name in names if name != "fill_holes")  # the source mesh is kept as it is
    if method in {'SMOOTH', 'CONTOUR'} and settings.transition == 'SWEEP':
        names += ("sweep_axis", "sweep_strength")
    return names + ("keyframe",)


def morph_options():
    """The operator's options (also the panel's settings), with the engine's defaults."""
    return {
        "method": bpy.props.EnumProperty(name="Method", items=METHOD_ITEMS, default='VERTEX_BLEND'),
        "key_count": bpy.props.IntProperty(name="Keys", default=6, min=2, max=256,
                                           description="Shape keys from source to target, both included"),
        "part_source": bpy.props.EnumProperty(name="Parts", items=PART_SOURCES, default='AUTO',
                                              description="What makes a part"),
        "alignment": bpy.props.EnumProperty(name="Alignment", items=ALIGNMENT_ITEMS, default='PCA'),
        "placement": bpy.props.EnumProperty(
            name="Target Turn", items=PLACEMENT_ITEMS, default='UPRIGHT',
            description="How the target is turned where the morph ends (parts are paired by the whole alignment "
                        "either way)"),
        "size": bpy.props.EnumProperty(
            name="Size Change", items=SIZE_ITEMS, default='SHAPE',
            description="How the size changes between models of different sizes"),
        "similarity_threshold": bpy.props.FloatProperty(
            name="Match Threshold", default=0.25, min=0.001, max=2.0, precision=3,
            description="How different two parts may be and still be paired, as a share of the model's size "
                        "(higher: more parts pair up)"),
        "matching": bpy.props.EnumProperty(
            name="Part Pairing", items=MATCHING_ITEMS, default='GROUPS',
            description="How the parts of the two models are paired (the Part Pairs list overrides it)"),
        "part_pairs": bpy.props.StringProperty(
            name="Part Pairs", default="",
            description="Explicit part pairs, e.g. 'body = fuselage, wing, tail; propeller = engine': per pair the "
                        "source parts, '=', the target parts (names or labels, separated by ','); pairs separated by "
                        "';'. Empty: paired automatically"),
        "use_modifiers": bpy.props.BoolProperty(
            name="Use Modifiers", default=True,
            description="Read the meshes as shown (modifiers and shape keys applied); off: the base meshes"),
        "relink": bpy.props.BoolProperty(name="Re-link Parts", default=True,
                                         description="Parts that are attached to each other stay attached"),
        "blend_parts": bpy.props.StringProperty(
            name="Blend Only", default="",
            description="Names of the source parts that blend, separated by ';' (empty: all matched parts)"),
        "targets": bpy.props.StringProperty(
            name="Targets", default="",
            description="Recombine, Smooth: the chain of targets, object or collection names separated by ';' "
                        "(source → first → second …; empty: the single target)"),
        "order": bpy.props.EnumProperty(name="Swap Order", items=ORDER_ITEMS, default='CENTRED_BY_SIZE',
                                        description="Recombine: when each matched part swaps"),
        "symmetric_switch": bpy.props.BoolProperty(
            name="Swap Symmetric Parts Together", default=True,
            description="Recombine: mirrored or repeated parts swap in the same key"),
        "enforce_contacts": bpy.props.BoolProperty(
            name="Keep Contacts", default=True,
            description="Recombine: parts that touched each other still touch while they swap"),
        "brush": bpy.props.StringProperty(
            name="Swapped Parts", default="",
            description="Recombine: numbers of source parts (separated by spaces) that are replaced by their "
                        "target part all the way through (or use Swap Selected Parts on the result)"),
        "topology": bpy.props.EnumProperty(
            name="Result Mesh", items=TOPOLOGY_ITEMS, default='COMBINED',
            description="Spherical, Smooth: which mesh the morph is made of"),
        "fill_holes": bpy.props.BoolProperty(
            name="Fill Holes", default=True,
            description="Spherical, Smooth: close holes in open parts first (these methods need closed parts)"),
        "vertex_blend_fallback": bpy.props.BoolProperty(
            name="Vertex Blend Fallback", default=False,
            description="Spherical: parts with handles or other shapes it cannot map (not closed and ball-like) "
                        "blend like Vertex Blend instead of stopping with an error"),
        "layers": bpy.props.IntProperty(
            name="Layers", default=41, min=3, max=1000,
            description="Smooth: steps the morph is computed at (more: smoother paths through middle models, "
                        "slower)"),
        "surface_smoothness": bpy.props.FloatProperty(
            name="Smoothing", default=200.0, min=0.0, max=1e6, soft_max=1e4,
            description="Smooth: how soft the in-betweens look (0: every point travels its own smooth path; higher: "
                        "the surface stays smoother mid-way)"),
        "detail_transfer": bpy.props.BoolProperty(
            name="Keep Detail", default=True,
            description="Smooth: add each key's fine detail back on the smooth in-betweens"),
        "use_sharp_edges": bpy.props.BoolProperty(
            name="Keep Sharp Edges", default=True,
            description="Smooth: edges marked sharp in the key shapes stay sharp through the morph"),
        "transition": bpy.props.EnumProperty(name="Transition", items=TRANSITION_ITEMS, default='UNIFORM',
                                             description="Smooth, Contour: how the change spreads over the model"),
        "sweep_axis": bpy.props.EnumProperty(name="Sweep Axis", items=SWEEP_AXIS_ITEMS, default='+Z',
                                             description="Smooth, Contour (X or Y): the axis and direction of a sweep "
                                                         "(Contour: in the curves' own plane)"),
        "sweep_strength": bpy.props.FloatProperty(
            name="Sweep Strength", default=0.5, min=0.0, max=0.95,
            description="Smooth: how far the leading end runs ahead (at most a third of the morph at 1)"),
        "live_preview": bpy.props.BoolProperty(
            name="Live Preview", default=True,
            description="Recombine, Smooth, Contour: while you drag Morph or play the animation, show the exact "
                        "in-between for that moment (not only the mix, or for Contour the nearest, of the stored keys); "
                        "files keep the stored keys"),
        "contour_subdivision": bpy.props.IntProperty(
            name="Subdivision", default=2, min=0, max=5,
            description="Contour: levels of subdivision of the blending surface (seed 002 §2.1; each makes it 4 times "
                        "finer: smoother in-betweens, slower)"),
        "sharp_angle": bpy.props.FloatProperty(
            name="Sharp Corners", default=0.0, min=0.0, max=179.0, precision=0,
            description="Contour: corners of the key shapes turning at least this many degrees stay sharp through the "
                        "blend (seed 002 §2.4.2; 0: none)"),
        "keyframe": bpy.props.BoolProperty(name="Animate", default=False,
                                           description="Keyframe the morph slider over a frame range"),
        "frame_start": bpy.props.IntProperty(name="Start", default=1),
        "frame_end": bpy.props.IntProperty(name="End", default=100),
    }


# ---- shape analysis (Jain et al. 2012 §3.1) ------------------------------------------

#: The analysis' part sources: the morph's, plus the automatic segmentation of one-piece meshes.
ANALYSIS_PART_SOURCES = PART_SOURCES + (
    ('AUTOMATIC', "Automatic",
     "Cut one-piece meshes such as characters into Part Count meaningful parts (CGAL's SDF segmentation; "
     "slow on large meshes, closed manifold meshes only)"),
)


def analysis_options():
    """The analyze operator's options (also the panel's analysis settings); the defaults are
    shapeblend.analyze's (the paper's for the contact distance and the symmetry support)."""
    return {
        "part_source": bpy.props.EnumProperty(name="Parts", items=ANALYSIS_PART_SOURCES, default='AUTO',
                                              description="What makes a part"),
        "part_count": bpy.props.IntProperty(
            name="Part Count", default=6, min=1, max=64,
            description="Number of parts of the automatic segmentation"),
        "sample_spacing": bpy.props.FloatProperty(
            name="Sample Spacing", default=1.0, min=0.05, max=50.0, precision=2, subtype='PERCENTAGE',
            description="Distance between neighbouring samples, in % of the model's bounding-box diagonal "
                        "(a part gets about area / spacing² samples, 32 to 4096)"),
        "contact_distance": bpy.props.FloatProperty(
            name="Contact Distance", default=0.1, min=0.001, max=10.0, precision=3, subtype='PERCENTAGE',
            description="Samples closer than this (% of the bounding-box diagonal) to another part touch it "
                        "(paper: 0.1 %)"),
        "symmetry_support": bpy.props.FloatProperty(
            name="Symmetry Support", default=80.0, min=1.0, max=100.0, precision=0, subtype='PERCENTAGE',
            description="A symmetry is accepted when it maps at least this share of the parts onto "
                        "similar parts (paper: 80 %)"),
        "seed": bpy.props.IntProperty(name="Seed", default=0, min=0,
                                      description="Seed of the sampling and of the symmetry search"),
        "use_modifiers": bpy.props.BoolProperty(
            name="Use Modifiers", default=True,
            description="Analyse the meshes as shown (modifiers and shape keys applied); off: the base meshes"),
    }


def _get(options, name):
    return options[name] if isinstance(options, dict) else getattr(options, name)


def analyze_keywords(options) -> dict:
    """shapeblend.analyze's keywords for the settings `options` (the operator, the panel's settings
    or a dict with the names of analysis_options())."""
    automatic = _get(options, "part_source") == 'AUTOMATIC'
    return {
        "segmentation": "automatic" if automatic else "given",
        "part_count": int(_get(options, "part_count")),
        "spacing": float(_get(options, "sample_spacing")) / 100.0,
        "contact_distance": float(_get(options, "contact_distance")) / 100.0,
        "symmetry_support": float(_get(options, "symmetry_support")) / 100.0,
        "seed": int(_get(options, "seed")),
    }


def read_settings(options) -> tuple[str, bool]:
    """mesh_io.read_model's (part_source, evaluated) for the settings `options`."""
    part_source = _get(options, "part_source")
    return ('AUTO' if part_source == 'AUTOMATIC' else part_source), bool(_get(options, "use_modifiers"))


def _highlight_active_node(item, _context):
    from . import analysis_preview  # bpy-side module; imported late to keep props light
    analysis_preview.highlight_node(item)


def _level_changed(item, _context):
    if item.level_count and item.level > item.level_count - 1:
        item.level = item.level_count - 1  # re-enters this callback once with a valid level
        return
    first = next((i for i, node in enumerate(item.nodes) if node.level == item.level), -1)
    if first >= 0 and (item.active_node >= len(item.nodes) or item.nodes[item.active_node].level != item.level):
        item.active_node = first  # highlights it


class ShapeblendAnalysisNode(bpy.types.PropertyGroup):
    """One node of an analysed model's part hierarchy (a row of the panel's list)."""
    __annotations__ = {
        "level": bpy.props.IntProperty(name="Level"),
        "index": bpy.props.IntProperty(name="Index", description="Index of the node in its level"),
        "parent": bpy.props.IntProperty(name="Parent", default=-1,
                                        description="Index of the parent node in the previous level (-1: root)"),
        "children": bpy.props.StringProperty(name="Children", description="Indices of the children in the next level"),
        "parts": bpy.props.StringProperty(name="Parts", description="Part indices of the node, separated by spaces"),
        "part_names": bpy.props.StringProperty(name="Part Names"),
        "symmetry": bpy.props.StringProperty(name="Symmetry", description="The node's own symmetry"),
        "area": bpy.props.FloatProperty(name="Area"),
    }

    def part_indices(self) -> list[int]:
        return [int(p) for p in self.parts.split()]


class ShapeblendAnalysedModel(bpy.types.PropertyGroup):
    """An analysed model (`name`: the object or collection) with its preview and hierarchy."""
    __annotations__ = {
        "preview": bpy.props.PointerProperty(name="Preview", type=bpy.types.Object,
                                             description="The copy of the model coloured by part"),
        "collection": bpy.props.PointerProperty(name="Collection", type=bpy.types.Collection,
                                                description="The collection of the preview objects"),
        "cache_key": bpy.props.StringProperty(name="Cache Key"),
        "from_cache": bpy.props.BoolProperty(name="From Cache",
                                             description="The last analysis was loaded from the cache"),
        "engine_ms": bpy.props.FloatProperty(name="Engine Time", description="Time the engine took (ms)"),
        "analysis_ms": bpy.props.FloatProperty(
            name="Analysis Time", description="Time the last run took to get the analysis: analysing, or loading "
                                              "it from the cache (ms)"),
        "total_ms": bpy.props.FloatProperty(name="Total Time", description="Time of the last run (ms)"),
        "summary": bpy.props.StringProperty(name="Summary"),
        "part_count": bpy.props.IntProperty(name="Parts"),
        "symmetry": bpy.props.StringProperty(name="Symmetry"),
        "level_count": bpy.props.IntProperty(name="Levels"),
        "level": bpy.props.IntProperty(name="Level", min=0, default=0, update=_level_changed,
                                       description="Hierarchy level shown in the list: 0 is the whole model, "
                                                   "the last level its single parts"),
        "nodes": bpy.props.CollectionProperty(type=ShapeblendAnalysisNode),
        "active_node": bpy.props.IntProperty(name="Node", default=0, update=_highlight_active_node,
                                             description="The node highlighted in the preview"),
    }


class ShapeblendAnalysisSettings(bpy.types.PropertyGroup):
    """The panel's analysis settings and what it browses (scene.shapeblend.analysis)."""
    __annotations__ = {
        **analysis_options(),
        "cache_next_to_blend": bpy.props.BoolProperty(
            name="Cache Next to .blend", default=False,
            description="Also keep the analyses in a folder next to the saved .blend file "
                        "(<file>.shapeblend_cache); they are always stored inside the .blend"),
        "models": bpy.props.CollectionProperty(type=ShapeblendAnalysedModel),
        "active_model": bpy.props.IntProperty(name="Analysed Model", default=-1),
    }


def _poll_model(_self, ob):
    return ob.type in {'MESH', 'EMPTY', 'CURVE', 'FONT'}


class ShapeblendChainTarget(bpy.types.PropertyGroup):
    """One target of the panel's ordered target list (a recombination chain): an object or a collection."""
    __annotations__ = {
        "object": bpy.props.PointerProperty(name="Object", type=bpy.types.Object, poll=_poll_model),
        "collection": bpy.props.PointerProperty(name="Collection", type=bpy.types.Collection),
    }

    def model_name(self) -> str:
        return self.collection.name if self.collection else (self.object.name if self.object else "")


class ShapeblendPartPair(bpy.types.PropertyGroup):
    """One row of the panel's part pair list: source parts ↔ target parts, names or labels separated by ','."""
    __annotations__ = {
        "source": bpy.props.StringProperty(name="Source Parts", description="Source part names or labels, separated "
                                                                            "by ',' (a model of objects: object names)"),
        "target": bpy.props.StringProperty(name="Target Parts", description="Target part names or labels, separated "
                                                                            "by ','"),
    }


class ShapeblendSettings(bpy.types.PropertyGroup):
    """The panel's choices (scene.shapeblend)."""
    __annotations__ = {
        "source_object": bpy.props.PointerProperty(name="Source", type=bpy.types.Object, poll=_poll_model,
                                                   description="Source object (empty: the active object)"),
        "source_collection": bpy.props.PointerProperty(name="Source Collection", type=bpy.types.Collection,
                                                       description="Use a collection as the source instead"),
        "target_object": bpy.props.PointerProperty(name="Target", type=bpy.types.Object, poll=_poll_model,
                                                   description="Target object (empty: the other selected object)"),
        "target_collection": bpy.props.PointerProperty(name="Target Collection", type=bpy.types.Collection,
                                                       description="Use a collection as the target instead"),
        **morph_options(),
        "chain": bpy.props.CollectionProperty(
            type=ShapeblendChainTarget, name="Targets",
            description="Recombine, Smooth: the targets in order (source → first → second …); empty: the Target above"),
        "active_chain_target": bpy.props.IntProperty(name="Active Target", default=0),
        "pair_list": bpy.props.CollectionProperty(
            type=ShapeblendPartPair, name="Part Pairs",
            description="Vertex Blend, Spherical, Smooth: explicit part pairs (empty: paired automatically)"),
        "active_pair": bpy.props.IntProperty(name="Active Pair", default=0),
        "analysis": bpy.props.PointerProperty(type=ShapeblendAnalysisSettings),
    }

    def model_name(self, role: str) -> str:
        collection = getattr(self, f"{role}_collection")
        ob = getattr(self, f"{role}_object")
        return collection.name if collection else (ob.name if ob else "")

    def chain_names(self) -> str:
        """The ordered target list as the operator's `targets` ("B;C;D"), empty rows left out."""
        return ";".join(name for name in (item.model_name() for item in self.chain) if name)

    def pair_text(self) -> str:
        """The part pair list as the operator's `part_pairs` ("a, b = c; d = e"), empty rows left out."""
        return "; ".join(f"{row.source.strip()} = {row.target.strip()}" for row in self.pair_list
                         if row.source.strip() or row.target.strip())
