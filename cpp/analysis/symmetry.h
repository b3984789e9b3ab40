#pragma once
/// Symmetry detection of Jain et al. 2012 §3.1 ("Symmetry Detection"): the dominant global
/// symmetry of a set of parts by RANSAC over part-centre candidates [BBW*08].
///
/// Candidates (paper): a reflection from two parts j, k (normal c_k − c_j, through their midpoint),
/// a translation by c_k − c_j, a rotation from the circle through three part centres (axis: the
/// normal of their plane, centre: the circumcentre). Refinements, all deterministic:
/// - only parts that match (similar singular values) are drawn together, since a symmetry maps a
///   part onto a similar one; this raises RANSAC's hit rate on shapes with many different parts;
/// - when there are at most `trials` such pairs (triples), all of them are tried instead of draws;
/// - each triple gives three rotations, one per pair of its centres (the arc from one to the
///   other), so a triple holding two neighbours of a ring of n parts yields 2π/n;
/// - on equal support the generator beats its multiples (an offset or angle at most 3/4 of the
///   other's wins: a row of parts gets its step, a ring 2π/n rather than 4π/n), else the smaller
///   mean centre error, else the first candidate found.
#include <cstdint>
#include <span>
#include <vector>

#include "analysis/eigen_transform.h"
#include "analysis/sampling.h"

namespace shapeblend {

enum class SymmetryKind { None, Reflection, Translation, Rotation };

/// A symmetry transformation K and how well the parts support it.
struct Symmetry {
    SymmetryKind kind = SymmetryKind::None;
    /// reflection: plane n·(x − point) = 0, |n| = 1, its largest-magnitude coordinate positive; point: the
    /// midpoint of the two generating centres
    Vector3 normal = Vector3::UnitX(), point = Vector3::Zero();
    Vector3 offset = Vector3::Zero();  ///< translation: x + offset (sign: its largest-magnitude coordinate positive)
    /// rotation about the line centre + t·axis, |axis| = 1; centre: the circumcentre of the generating
    /// centres (on the axis, in their plane)
    Vector3 axis = Vector3::UnitZ(), centre = Vector3::Zero();
    double angle = 0.0;        ///< rotation angle in [0, π] (radians, right-handed about axis)
    double support = 0.0;      ///< α(K) / #parts of the subset, in [0, 1]
    /// Per part of the input subset (same order): the shape part id (an element of
    /// SymmetryInput::parts) that K maps it onto, -1 if none (a part supported only through K⁻¹,
    /// such as the last of a row, has -1 here).
    std::vector<int> partner;

    Vector3 apply(const Vector3& p) const;    ///< K p (identity for None; Rodrigues' formula for rotations)
    Vector3 inverse(const Vector3& p) const;  ///< K⁻¹ p
};

struct SymmetryOptions {
    double min_support = 0.8;  ///< a kind is accepted at ≥ 80 % support (paper)
    /// RANSAC draws per kind: pairs for reflections and translations, triples for rotations (each
    /// triple gives three rotations). Subsets with at most this many matching pairs (triples) are
    /// enumerated instead. ≥ 1.
    int trials = 400;
    /// K maps a part centre onto a partner's centre within this fraction of the bounding-box diagonal.
    double position_tolerance = 0.01;
    /// Parts match when their singular values agree within this relative difference (paper: "similar"),
    /// or differ by at most the position tolerance (position_tolerance·diagonal): the singular values
    /// are standard deviations of the same samples whose mean is the centre, and differences below the
    /// analysis's resolution — the thickness of thin parts, the extents of parts with few samples —
    /// are sampling noise (on the planes of ../shared/data, a purely relative test rejected most
    /// mirrored pairs for their thinnest singular value).
    double eigenvalue_tolerance = 0.1;
    /// ...and when the part's samples mapped by K lie, on average, within this fraction of the diagonal
    /// (plus half the partner's sample spacing, the distance between two samplings of one surface)
    /// of the partner's samples. The paper compares eigenvalues only, which cannot tell a mirror image
    /// from a copy; this check can, so that rows and pinwheels of chiral parts get their translation or
    /// rotation rather than a false reflection. Measured on 32 samples per part (evenly strided) against
    /// a kd-tree of all the partner's samples. A mirror image is only told apart when it deviates by
    /// more than this on average, i.e. for parts whose chirality is large against the diagonal (a bent
    /// chain of three boxes about 1/6 of the diagonal long deviates by ≈ 3 % of the diagonal; a corner
    /// of three arms of lengths 2 : 1.2 : 0.8 only by ≈ 1 %, which passes for a copy).
    double shape_tolerance = 0.01;
    std::uint64_t seed = 0;
};

/// What the detectors need of each part. Part centres c and singular values s come from the frames
/// (EigenTransform::centre, ::singular_values), the shape check from the samples (#S×3 each).
/// A part with no samples neither generates candidates nor matches (partner -1), but counts in the
/// subset size.
struct SymmetryInput {
    std::span<const EigenTransform> frames;  ///< per part of the shape
    std::span<const PartSamples> samples;    ///< per part of the shape (same count)
    std::vector<int> parts;  ///< the subset to analyse (a hierarchy node; all parts for the shape), distinct ids
    double diagonal = 1.0;   ///< bounding-box diagonal of the whole shape (> 0; tolerances are relative to it)
};

/// The best candidate of one kind (support = the largest α found, possibly below min_support). A part
/// p supports K when K maps it onto a matching part q: |K c_p − c_q| ≤ position_tolerance·diagonal,
/// |s_p − s_q| ≤ max(eigenvalue_tolerance·max(s_p, s_q), position_tolerance·diagonal) componentwise,
/// and the shape check. For
/// translations and rotations, also when K⁻¹ does (the last part of a row has no forward image). A
/// part on a reflection plane or within the position tolerance of a rotation axis may be its own
/// partner (never under a translation; offsets and rotation steps that move the generating parts by
/// less than the position tolerance are no candidates, being indistinguishable from the identity).
/// Kind None (support 0, partner all -1) when there is no candidate: fewer than two parts with
/// samples (three non-collinear matching ones for a rotation), or no matching pair.
/// Deterministic for options.seed (each kind draws from its own stream).
/// \throws InvalidInput for mismatched frames/samples, part ids out of range or repeated, a
/// diagonal that is not positive and finite, bad options (negative or NaN tolerances, trials < 1),
/// non-finite frames or samples of a subset part.
Symmetry detect_reflection(const SymmetryInput& input, const SymmetryOptions& options = {});
Symmetry detect_translation(const SymmetryInput& input, const SymmetryOptions& options = {});
Symmetry detect_rotation(const SymmetryInput& input, const SymmetryOptions& options = {});

/// The paper's order: the best reflection if its support reaches min_support, else the best
/// translation if it does, else the best rotation if it does, else kind None (support 0, partner all
/// -1). Fewer than two parts (an empty subset included): None. Throws as the detectors do.
Symmetry dominant_symmetry(const SymmetryInput& input, const SymmetryOptions& options = {});

}  // namespace shapeblend
