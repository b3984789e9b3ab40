#pragma once
/// The whole offline analysis of Jain et al. 2012 §3.1 for one shape, computed once and cached.
#include <cstdint>
#include <string>
#include <vector>

#include "analysis/contacts.h"
#include "analysis/eigen_transform.h"
#include "analysis/hierarchy.h"
#include "analysis/sampling.h"
#include "analysis/segmentation.h"
#include "analysis/symmetry.h"
#include "core/progress.h"
#include "core/shape.h"

namespace shapeblend {

enum class PartSource {
    Given,      ///< the shape's own part labels (objects, materials, vertex groups, ...)
    Loose,      ///< connected components (the paper's region growing)
    Automatic,  ///< SDF segmentation (single-piece meshes)
};

struct AnalysisOptions {
    PartSource segmentation = PartSource::Given;
    SdfSegmentationOptions sdf;
    SamplingOptions sampling;
    ContactOptions contacts;
    SymmetryOptions symmetry;
    HierarchyOptions hierarchy;
};

struct ShapeAnalysis {
    std::vector<int> face_parts;            ///< #F: part of each face, 0..P-1
    std::vector<std::int64_t> part_labels;  ///< #P: the label of each part (the shape's, or new ones)
    int triangle_count = 0;                 ///< #T of the shape's fan triangulation (sample triangles index it)
    double diagonal = 0.0;                  ///< bounding-box diagonal of the shape's faces
    std::vector<double> areas;              ///< #P
    std::vector<PartSamples> samples;       ///< #P
    std::vector<EigenTransform> frames;     ///< #P: T_{i,j}
    std::vector<Contact> contacts;
    std::vector<std::vector<int>> adjacency;  ///< #P
    Symmetry symmetry;                      ///< dominant global symmetry H_i
    Hierarchy hierarchy;
    std::uint64_t mesh_hash = 0;            ///< shape_hash of the analysed shape
    double ms_segmentation = 0, ms_sampling = 0, ms_contacts = 0, ms_symmetry = 0, ms_hierarchy = 0, ms_total = 0;

    int part_count() const { return static_cast<int>(part_labels.size()); }
};

/// Analyses `shape`: segmentation, sampling, eigen-transformations, contacts, symmetry, hierarchy.
/// A part of no area gets its distinct corners as samples; one part gives no contacts and symmetry
/// None; coincident duplicate parts stay separate parts in contact; faces without extent (all their
/// vertices in one point) are InvalidInput.
/// \throws InvalidInput for bad options, Unsupported when the automatic segmentation cannot handle
/// the mesh, Cancelled through `progress`.
ShapeAnalysis analyze(const Shape& shape, const AnalysisOptions& options = {}, const Progress& progress = Progress());

/// Checks every option's range (analyze and from_bytes call it).
/// \throws InvalidInput naming the first option out of range, the value received and the range.
void validate_options(const AnalysisOptions& options);

/// A 64-bit hash of everything the analysis depends on in a shape (vertices bit for bit, polygons,
/// part labels); a changed mesh gives another hash.
std::uint64_t shape_hash(const Shape& shape);

/// Versioned binary form of an analysis and of the options it was made with. `from_bytes` checks
/// the magic, the version and every size and index, and that the stored hash equals
/// `expected_hash` (the hash of the shape it is loaded for); \throws InvalidInput otherwise.
std::string to_bytes(const ShapeAnalysis& analysis, const AnalysisOptions& options);
ShapeAnalysis from_bytes(const std::string& bytes, std::uint64_t expected_hash, AnalysisOptions* options = nullptr);

}  // namespace shapeblend
