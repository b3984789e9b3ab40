#pragma once
/// A planned smooth blend (seed 002): what morph_smooth keeps of its work so that the slice at any
/// blend value T (§2.2 step 4, after the §2.4.4 warp) costs one pass over the output vertices — the
/// I-mesh and the details' interpolation of every blended surface, the keys on the shared surface, and
/// the parts kept as seed 000 §7 shows. The keys of a MorphSequence are these slices at its weights.
#include <optional>
#include <vector>

#include "core/geometry.h"
#include "core/types.h"
#include "smooth/detail_transfer.h"
#include "smooth/interpolator.h"

namespace shapeblend {

/// Where a key's normalized form stands in the output: x = turn · n · size + centre. The I-meshes are
/// solved in the keys' normalized forms (each centred and of unit size, the target turned as the
/// matching turns it); a slice is placed by the frame interpolated at its T (frame_at).
struct KeyFrame {
    Vector3 centre = Vector3::Zero();
    double size = 1.0;
    Matrix3 turn = Matrix3::Identity();  ///< the placement's turn of the key (placement_rotation · matching rotationᵀ)
};

struct SmoothPlan {
    /// One blended surface (the whole key shapes, or one matched part pair): output vertices
    /// [first, first + count).
    struct Surface {
        IMesh imesh;                         ///< §2.3: the smooth bases (or the keys themselves) along t
        IMesh detail_mesh;                   ///< the details' interpolation along t (detail transfer only)
        std::optional<SurfaceFrames> frames; ///< the frames the details are expressed in (detail transfer only)
        std::vector<RowMatrixX3d> keys;      ///< per key: the shared vertices on it (output coordinates, placed)
        int first = 0, count = 0;
    };
    /// A part one key has and the other lacks (§7): shown on its side of T = 0.5, else collapsed to its
    /// centroid; either way moved as the output vertex `carrier` of the nearest blended surface moves
    /// from its place on this part's key.
    struct KeptPart {
        int shape = 0;                       ///< 0 source-only, 1 target-only
        RowMatrixX3d output;                 ///< its vertices' output positions
        Vector3 centroid = Vector3::Zero();
        int first = 0;
        int carrier = -1;                    ///< −1: none
        Vector3 carrier_at_key = Vector3::Zero();
    };

    std::vector<Surface> surfaces;
    std::vector<KeptPart> kept;
    std::vector<double> key_times;           ///< t of each key shape
    Warp warp;                               ///< §2.4.4; empty = uniform
    bool detail_transfer = true;
    RowMatrixX3d warp_coordinates;           ///< #V×3: each vertex's argument of the warp (zeros without one)
    int vertex_count = 0;
    std::vector<KeyFrame> frames;            ///< per key (issue 12 item 3: SizeMode::World gives size 1, one centre)
    /// SizeMode::Shape with two keys: each slice's normalized form is rescaled to key_extents' track (as
    /// frame_at's) before it is placed, so that the output's size is s₀^(1−T) s₁^T (surface_extent).
    bool renormalize = false;
    std::vector<SurfaceExtent> key_extents;  ///< per key: surface_extent of the blended surfaces' normalized form
    RowMatrixX3i triangles;                  ///< the blended surfaces' triangles (output vertex ids)

    /// The frame at blend value T: log size and centre on the natural cubic spline through the keys' (for
    /// two keys: the size geometric, s₀^(1−T) s₁^T, the centre linear), the turn between keys k and k+1 at
    /// constant angular speed (partial_turn).
    KeyFrame frame_at(double T) const;

    /// The slice at T in [0, 1] (\throws InvalidInput otherwise): out #V×3 float32 output positions; a
    /// key's time without a warp gives that key's positions exactly. progress (may be null): #V, the t
    /// each vertex's slice took.
    void slice(double T, float* out, float* progress = nullptr) const;
    /// Surface s's slice at per-vertex progress `at` (#s.count), with the details added back: out #s.count×3.
    void evaluate(const Surface& s, const std::vector<double>& at, RowMatrixX3d& out) const;
};

}  // namespace shapeblend
