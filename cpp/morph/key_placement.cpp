#include "morph/key_placement.h"

#include <cmath>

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

Matrix3 partial_turn(const Matrix3& R, double u) {
    const Eigen::AngleAxisd full(R);
    return Eigen::AngleAxisd(u * full.angle(), full.axis()).toRotationMatrix();
}

KeyPlacement key_placement(const PairAlignment& alignment, SizeMode size, double w) {
    const Placement& source = alignment.source;
    const Placement& target = alignment.target;
    KeyPlacement key;
    const Matrix3 correction = alignment.placement_rotation * target.rotation.transpose();
    key.turned = w > 0.0 && !correction.isIdentity(1e-15);
    if (key.turned) key.turn = partial_turn(correction, w);
    key.scale = size == SizeMode::World ? (1.0 - w) * source.scale + w * target.scale
                                        : std::pow(source.scale, 1.0 - w) * std::pow(target.scale, w);
    key.centre = alignment.mode == AlignmentMode::World ? Vector3((1.0 - w) * source.centre + w * target.centre)
                                                        : source.centre;
    key.renormalize = size == SizeMode::Shape && w > 0.0 && w < 1.0;
    return key;
}

void place_positions(const KeyPlacement& at, const SurfaceExtent& extent, const RowMatrixX3d& p, RowMatrixX3d& out) {
    Matrix3 linear = at.turned ? Matrix3(at.turn.transpose()) : Matrix3::Identity();  // row vectors: p Mᵀ
    Eigen::RowVector3d origin = Eigen::RowVector3d::Zero();
    double scale = at.scale;
    if (at.renormalize && extent.size > 0.0) origin = extent.centre.transpose(), scale *= at.unit / extent.size;
    if (at.turned || at.renormalize) out = ((p.rowwise() - origin) * (linear * scale)).rowwise() + at.centre.transpose();
    else out = (p * at.scale).rowwise() + at.centre.transpose();  // the ends: as the world blend writes them
}

RowMatrixX3i output_triangles(const MorphSequence& sequence) {
    const std::vector<int>& offsets = sequence.face_offsets;
    Eigen::Index count = 0;
    for (std::size_t f = 0; f + 1 < offsets.size(); ++f) count += offsets[f + 1] - offsets[f] - 2;
    RowMatrixX3i triangles(count, 3);
    Eigen::Index t = 0;
    for (std::size_t f = 0; f + 1 < offsets.size(); ++f)
        for (int c = offsets[f] + 1; c + 1 < offsets[f + 1]; ++c)
            triangles.row(t++) << sequence.face_indices[offsets[f]], sequence.face_indices[c], sequence.face_indices[c + 1];
    return triangles;
}

}  // namespace shapeblend
