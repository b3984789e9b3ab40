#include "analysis/shape_analysis.h"

#include <bit>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>

#include "analysis/components.h"
#include "core/errors.h"
#include "core/geometry.h"
#include "core/timing.h"

namespace shapeblend {
namespace {

std::string str(double value) {
    std::ostringstream out;
    out.precision(17);
    out << value;
    return out.str();
}

/// \throws InvalidInput unless lowest ≤ value ≤ highest (and finite); `hint` says what to pass.
void check_real(double value, const char* what, double lowest, double highest, const char* hint) {
    if (!(value >= lowest && value <= highest))
        throw InvalidInput(std::string(what) + " must lie in [" + str(lowest) + ", " + str(highest) + "], got " +
                           str(value) + "; " + hint);
}
/// The same with an excluded lower bound: lowest < value ≤ highest.
void check_positive(double value, const char* what, double highest, const char* hint) {
    if (!(value > 0.0 && value <= highest))
        throw InvalidInput(std::string(what) + " must lie in (0, " + str(highest) + "], got " + str(value) + "; " + hint);
}
void check_integer(std::int64_t value, const char* what, std::int64_t lowest, std::int64_t highest, const char* hint) {
    if (value < lowest || value > highest)
        throw InvalidInput(std::string(what) + " must be an integer in [" + std::to_string(lowest) + ", " +
                           std::to_string(highest) + "], got " + std::to_string(value) + "; " + hint);
}

/// The limits of validate_options (the Python package checks the same ranges).
constexpr int kMaxSdfParts = 64;  // sdf_segmentation's own limit
constexpr int kMaxSamplesPerPart = 1 << 20;
constexpr int kMaxTrials = 1'000'000;
constexpr int kMaxLevels = 1'024;

std::string prefix(const Shape& shape) { return shape.name.empty() ? std::string("shape: ") : shape.name + ": "; }

/// The invariants make_shape establishes, checked again because a Shape is a plain struct.
void check_shape(const Shape& shape) {
    const std::string p = prefix(shape);
    if (shape.face_offsets.size() < 2 || shape.face_offsets.front() != 0 ||
        static_cast<std::size_t>(shape.face_offsets.back()) != shape.face_indices.size())
        throw InvalidInput(p + "the mesh has no faces or inconsistent face offsets; build shapes with make_shape");
    for (int f = 0; f < shape.face_count(); ++f)
        if (shape.face_offsets[f + 1] - shape.face_offsets[f] < 3)
            throw InvalidInput(p + "face " + std::to_string(f) + " has fewer than 3 vertices; build shapes with make_shape");
    for (const int v : shape.face_indices)
        if (v < 0 || v >= shape.vertex_count())
            throw InvalidInput(p + "face index " + std::to_string(v) + " is out of range for " +
                               std::to_string(shape.vertex_count()) + " vertices");
    if (static_cast<int>(shape.face_parts.size()) != shape.face_count())
        throw InvalidInput(p + "got " + std::to_string(shape.face_parts.size()) + " face parts for " +
                           std::to_string(shape.face_count()) + " faces");
    if (shape.part_count() < 1) throw InvalidInput(p + "the shape has no part labels; build shapes with make_shape");
    std::vector<char> used(static_cast<std::size_t>(shape.part_count()), 0);
    for (const int part : shape.face_parts) {
        if (part < 0 || part >= shape.part_count())
            throw InvalidInput(p + "face part " + std::to_string(part) + " is out of range for " +
                               std::to_string(shape.part_count()) + " parts");
        used[static_cast<std::size_t>(part)] = 1;
    }
    for (int part = 0; part < shape.part_count(); ++part)
        if (!used[static_cast<std::size_t>(part)])
            throw InvalidInput(p + "part label " + std::to_string(shape.part_labels[static_cast<std::size_t>(part)]) +
                               " has no faces; relabel with set_face_parts");
}

/// FNV-1a over 64-bit words, each word first scrambled by the murmur3/splitmix64 finalizer (so that
/// every input bit reaches every output bit); see shape_hash.
constexpr std::uint64_t kFnvOffset = 0xcbf29ce484222325ull, kFnvPrime = 0x100000001b3ull;
constexpr std::uint64_t fmix64(std::uint64_t x) {
    x ^= x >> 33;
    x *= 0xff51afd7ed558ccdull;
    x ^= x >> 33;
    x *= 0xc4ceb9fe1a85ec53ull;
    x ^= x >> 33;
    return x;
}
struct WordHash {
    std::uint64_t h = kFnvOffset;
    void add(std::uint64_t word) { h = (h ^ fmix64(word)) * kFnvPrime; }
    template <typename Integer>
    void add_all(const std::vector<Integer>& values) {
        add(values.size());
        for (const Integer v : values) add(static_cast<std::uint64_t>(v));
    }
};

}  // namespace

void validate_options(const AnalysisOptions& o) {
    if (o.segmentation != PartSource::Given && o.segmentation != PartSource::Loose &&
        o.segmentation != PartSource::Automatic)
        throw InvalidInput("segmentation must be Given, Loose or Automatic, got the value " +
                           std::to_string(static_cast<int>(o.segmentation)));
    check_integer(o.sdf.part_count, "part_count (SDF clusters)", 1, kMaxSdfParts,
                  "it is the number of parts the automatic segmentation looks for, e.g. 6");
    check_real(o.sdf.smoothing_lambda, "smoothing (SDF smoothing lambda)", 0.0, 1.0, "CGAL's default is 0.26");
    check_positive(o.sampling.relative_spacing, "spacing", 1.0,
                   "it is the sample spacing as a fraction of the bounding-box diagonal, e.g. 0.01");
    check_integer(o.sampling.min_samples, "min_samples", 1, kMaxSamplesPerPart, "e.g. 8");
    check_integer(o.sampling.max_samples, "max_samples", o.sampling.min_samples, kMaxSamplesPerPart,
                  "it must be at least min_samples, e.g. 4096");
    check_positive(o.contacts.relative_distance, "contact_distance", 1.0,
                   "it is a fraction of the bounding-box diagonal; the paper uses 0.001");
    check_real(o.symmetry.min_support, "symmetry_support", 0.0, 1.0, "the paper accepts a symmetry at 0.8");
    check_integer(o.symmetry.trials, "symmetry_trials", 1, kMaxTrials, "e.g. 400");
    check_positive(o.symmetry.position_tolerance, "symmetry position_tolerance", 1.0, "e.g. 0.01");
    check_real(o.symmetry.eigenvalue_tolerance, "symmetry eigenvalue_tolerance", 0.0, 1e6, "e.g. 0.1");
    check_positive(o.symmetry.shape_tolerance, "symmetry shape_tolerance", 1.0, "e.g. 0.01");
    check_real(o.hierarchy.near_plane, "hierarchy near_plane", 0.0, 1e6, "e.g. 0.05");
    check_positive(o.hierarchy.size_exception, "hierarchy size_exception", 1.0, "the paper uses 0.95");
    check_integer(o.hierarchy.max_levels, "hierarchy max_levels", 1, kMaxLevels, "e.g. 64");
}

/// FNV-1a over 64-bit words w (h = (h ⊕ fmix64(w)) · 0x100000001b3, from the FNV offset basis
/// 0xcbf29ce484222325), fmix64 being MurmurHash3's 64-bit finalizer, over in this order: #V, the
/// IEEE-754 bit patterns of the 3·#V coordinates (row by row), then each of face_indices,
/// face_offsets, face_parts and part_labels as its length followed by its values (each widened to
/// 64 bits); the result is fmix64(h). Independent of the machine's byte order; the name is not
/// hashed (renaming an object keeps its analysis valid).
std::uint64_t shape_hash(const Shape& shape) {
    WordHash hash;
    hash.add(static_cast<std::uint64_t>(shape.vertices.rows()));
    for (Eigen::Index r = 0; r < shape.vertices.rows(); ++r)
        for (int c = 0; c < 3; ++c) hash.add(std::bit_cast<std::uint64_t>(shape.vertices(r, c)));
    hash.add_all(shape.face_indices);
    hash.add_all(shape.face_offsets);
    hash.add_all(shape.face_parts);
    hash.add_all(shape.part_labels);
    return fmix64(hash.h);
}

ShapeAnalysis analyze(const Shape& shape, const AnalysisOptions& options, const Progress& progress) {
    const auto start = Clock::now();
    validate_options(options);
    check_shape(shape);
    ShapeAnalysis a;
    a.mesh_hash = shape_hash(shape);

    // Segmentation: the shape's own parts, its loose parts, or SDF parts (on a relabelled copy).
    progress.report(0.0, "segmentation");
    auto t0 = Clock::now();
    const Shape* segmented = &shape;
    Shape relabelled;
    if (options.segmentation != PartSource::Given) {
        const std::vector<std::int64_t> labels = options.segmentation == PartSource::Loose
                                                     ? connected_components(shape)
                                                     : sdf_segmentation(shape, options.sdf);
        relabelled = shape;
        set_face_parts(relabelled, labels);
        segmented = &relabelled;
    }
    a.face_parts = segmented->face_parts;
    a.part_labels = segmented->part_labels;
    const int P = segmented->part_count();
    const Triangulation triangulation = triangulate(*segmented);
    if (triangulation.triangles.rows() > std::numeric_limits<int>::max())
        throw InvalidInput(prefix(shape) + "more than 2^31-1 triangles are not supported");
    a.triangle_count = static_cast<int>(triangulation.triangles.rows());
    const std::vector<Part> parts = split_parts(*segmented, triangulation);

    a.diagonal = bounding_box_diagonal(shape);
    if (!(a.diagonal > 0.0) || !std::isfinite(a.diagonal)) {
        const Vector3 at = shape.vertices.row(shape.face_indices.front()).transpose();
        throw InvalidInput(prefix(shape) + "the faces have no extent (every face vertex lies at (" + str(at.x()) +
                           ", " + str(at.y()) + ", " + str(at.z()) +
                           ")), so there is nothing to analyse; give a mesh with a size");
    }
    a.areas.assign(static_cast<std::size_t>(P), 0.0);
    for (int p = 0; p < P; ++p)
        for (const int t : parts[static_cast<std::size_t>(p)].triangles)
            a.areas[static_cast<std::size_t>(p)] += triangle_area(shape.vertices, triangulation.triangles, t);
    a.ms_segmentation = ms_since(t0);

    // Sampling and the eigen-transformations T_{i,j} of the parts' samples.
    progress.report(0.1, "sampling");
    t0 = Clock::now();
    a.samples = sample_parts(*segmented, triangulation, parts, options.sampling);
    a.frames.reserve(static_cast<std::size_t>(P));
    for (const PartSamples& s : a.samples) a.frames.push_back(eigen_transform(s.points));
    a.ms_sampling = ms_since(t0);

    progress.report(0.5, "contacts");
    t0 = Clock::now();
    a.contacts = find_contacts(parts, a.samples, shape.vertices, triangulation.triangles, a.diagonal, options.contacts);
    a.adjacency = contact_adjacency(a.contacts, P);
    a.ms_contacts = ms_since(t0);

    progress.report(0.7, "symmetry");
    t0 = Clock::now();
    SymmetryInput symmetry_input;
    symmetry_input.frames = a.frames;
    symmetry_input.samples = a.samples;
    symmetry_input.parts.resize(static_cast<std::size_t>(P));
    std::iota(symmetry_input.parts.begin(), symmetry_input.parts.end(), 0);
    symmetry_input.diagonal = a.diagonal;
    a.symmetry = dominant_symmetry(symmetry_input, options.symmetry);
    a.ms_symmetry = ms_since(t0);

    progress.report(0.8, "hierarchy");
    t0 = Clock::now();
    HierarchyInput hierarchy_input;
    hierarchy_input.samples = a.samples;
    hierarchy_input.frames = a.frames;
    hierarchy_input.areas = a.areas;
    hierarchy_input.adjacency = a.adjacency;
    hierarchy_input.diagonal = a.diagonal;
    hierarchy_input.global_symmetry = a.symmetry;
    a.hierarchy = build_hierarchy(hierarchy_input, options.symmetry, options.hierarchy);
    a.ms_hierarchy = ms_since(t0);

    a.ms_total = ms_since(start);
    progress.report(1.0, "done");
    return a;
}

}  // namespace shapeblend
