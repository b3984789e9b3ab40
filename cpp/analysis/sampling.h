#pragma once
/// Blue-noise resampling of parts (Jain et al. 2012 §3.1 "Segmentation": every part is
/// re-sampled to a point cloud whose points are roughly equally spaced).
#include <cstdint>
#include <vector>

#include "core/shape.h"
#include "core/types.h"

namespace shapeblend {

struct SamplingOptions {
    /// Target spacing of the samples as a fraction of the shape's bounding-box diagonal; a part of
    /// area A gets about A / spacing² samples (sample count tied to area).
    double relative_spacing = 0.01;
    /// per part, however small (parts of no area get their corners): enough for a stable PCA frame,
    /// which symmetry detection compares between parts
    int min_samples = 32;
    int max_samples = 4096;    ///< per part, however large (the spacing then grows)
    std::uint64_t seed = 0;
};

/// Samples of one part: #S×3 positions on its triangles, roughly equally spaced (blue noise by
/// weighted sample elimination of an area-weighted random oversampling, Yuksel 2015), and the
/// triangle each lies on. Deterministic for a seed. A part of zero area yields its distinct
/// corner positions.
struct PartSamples {
    RowMatrixX3d points;
    std::vector<int> triangles;  ///< #S: ids into the Triangulation
    double spacing = 0.0;        ///< sqrt(area / #S): the typical distance between neighbouring samples
};

/// count: the number of samples wanted (clamped to [1, …]); part: the triangles to sample.
PartSamples blue_noise_samples(const RowMatrixX3d& vertices, const RowMatrixX3i& triangles, const Part& part,
                               int count, std::uint64_t seed);

/// Every part of a shape sampled with the counts of `options` (part p uses seed + p).
std::vector<PartSamples> sample_parts(const Shape& shape, const Triangulation& triangulation,
                                      const std::vector<Part>& parts, const SamplingOptions& options = {});

}  // namespace shapeblend
