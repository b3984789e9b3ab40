#pragma once
/// Placing the target against the source: orientation normalization of seed 000 §3 and
/// DESIGN.md "Placement" (centres matched, each shape its own size).
#include <string>
#include <vector>

#include "analysis/normalization.h"
#include "core/types.h"

namespace shapeblend {

enum class AlignmentMode {
    Pca,      ///< §3: centres and sizes normalized, orientation by PCA within max_rotation (default)
    Centres,  ///< centres and sizes normalized, orientations kept as they are in the world
    World,    ///< as Centres for matching and correspondence, but the target keeps its place in the
              ///< world: the output's centre travels from the source's to the target's
};

/// How the target is turned where the output shows it (DESIGN.md "Placement"; issue 12 item 4). The
/// matching (part matching, correspondences) always uses the alignment's full rotation.
enum class PlacementMode {
    Upright,  ///< only the matching rotation's turn about the up axis: the target keeps its up direction (default)
    Pca,      ///< the full matching rotation (before issue 12: a tilted target's last key lies tilted)
};

/// Maps world coordinates into the common normalized space (centre at 0, size 1):
/// p = rotation (x − centre) / scale.
struct Placement {
    Vector3 centre = Vector3::Zero();
    Matrix3 rotation = Matrix3::Identity();
    double scale = 1.0;

    RowMatrixX3d apply(const RowMatrixX3d& world) const;
};

struct PairAlignment {
    AlignmentMode mode = AlignmentMode::Pca;
    Placement source, target;  ///< source.rotation is always the identity; target.rotation matches (§3)
    /// How the output turns the target (world → the source's frame): target.rotation's turn about `up`
    /// (PlacementMode::Upright) or target.rotation itself (Pca); the identity for the other modes.
    Matrix3 placement_rotation = Matrix3::Identity();
    PlacementMode placement = PlacementMode::Upright;
    Vector3 up = Vector3::UnitZ();  ///< unit
    std::string candidate;     ///< which orientation won: "identity", "pca 12°", "world", ...
    double residual = 0.0;     ///< mean closest-sample distance of the placed pair (normalized units)
    double source_size = 1.0, target_size = 1.0;  ///< ShapeFrame::size of each, world units
};

struct AlignmentOptions {
    AlignmentMode mode = AlignmentMode::Pca;
    /// Largest rotation (radians) the PCA alignment may apply to the target: 45° corrects tilted
    /// models but never turns an upright model on its side or upside down; π allows any.
    double max_rotation = 0.7853981633974483;
    int samples = 300;                  ///< surface samples per shape for the fit residual
    double identity_preference = 0.05;  ///< keep the world orientation unless a PCA candidate fits this much better
    std::uint64_t seed = 0;
    PlacementMode placement = PlacementMode::Upright;
    Vector3 up = Vector3::UnitZ();  ///< the up axis of both shapes (any non-zero length; +Z in Blender)
};

/// The rotation about the unit axis `up` nearest to R (Frobenius norm): R's turn about up, the angle
/// θ = atan2(up · a, tr R − upᵀ R up) with a = (R₃₂ − R₂₃, R₁₃ − R₃₁, R₂₁ − R₁₂), which maximizes
/// tr(R_up(θ)ᵀ R). R itself when R turns about up only.
Matrix3 turn_about(const Matrix3& R, const Vector3& up);

/// The 24 rotations of the cube: signed axis permutations of determinant +1.
std::vector<Matrix3> cube_rotations();

/// PCA fixes principal axes only up to sign and, for near-equal variances, order; the candidates
/// are therefore R = A_s P A_tᵀ for the 24 rotations P of the cube (signed axis permutations of
/// determinant 1) that turn the target by at most max_rotation, plus the identity (so shapes
/// modelled in the same orientation stay so). The candidate with the smallest symmetric mean
/// closest-point distance between surface samples wins. placement_rotation follows options.placement.
/// \throws InvalidInput for an up axis of zero or non-finite length.
PairAlignment align_pair(const Shape& source, const Triangulation& source_triangles, const ShapeFrame& source_frame,
                         const Shape& target, const Triangulation& target_triangles, const ShapeFrame& target_frame,
                         const AlignmentOptions& options = {});

}  // namespace shapeblend
