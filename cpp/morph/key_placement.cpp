#include "morph/key_placement.h"

namespace shapeblend {

std::vector<int> part_uses(const std::vector<Part>& parts, int vertex_count) {
    std::vector<int> uses(static_cast<std::size_t>(vertex_count), 0);
    for (const Part& part : parts)
        for (const int v : part.vertices) ++uses[static_cast<std::size_t>(v)];
    return uses;
}

void blend_vertices(const RowMatrixX3d& source, const std::vector<BlendedPart>& blended, const std::vector<int>& uses,
                    double w, RowMatrixX3d& out) {
    out = source;
    for (const BlendedPart& part : blended) {
        if (part.target_part < 0 || !part.vertices || !part.average) continue;
        const std::vector<int>& vertices = *part.vertices;
        for (std::size_t j = 0; j < vertices.size(); ++j) {
            const int v = vertices[j];
            out.row(v) += w * (part.average->row(static_cast<Eigen::Index>(j)) - source.row(v)) / uses[static_cast<std::size_t>(v)];
        }
    }
}

KeyPlacement key_placement(const PairAlignment& alignment, double w) {
    const Placement& source = alignment.source;
    const Placement& target = alignment.target;
    KeyPlacement key;
    key.scale = (1.0 - w) * source.scale + w * target.scale;
    key.centre = alignment.mode == AlignmentMode::World ? Vector3((1.0 - w) * source.centre + w * target.centre)
                                                        : source.centre;
    return key;
}

}  // namespace shapeblend
