#include "core/shape.h"

#include <algorithm>
#include <limits>

#include "core/errors.h"

namespace shapeblend {
namespace {

constexpr std::int64_t kMaxCount = std::numeric_limits<int>::max();
constexpr double kMaxCoordinate = 1e30;

std::string prefix(const std::string& name) { return name.empty() ? std::string("shape: ") : name + ": "; }

}  // namespace

void set_face_parts(Shape& shape, std::span<const std::int64_t> labels) {
    const auto faces = static_cast<std::size_t>(std::max(0, shape.face_count()));
    if (labels.empty()) {
        shape.face_parts.assign(faces, 0);
        shape.part_labels = {0};
        return;
    }
    if (labels.size() != faces)
        throw InvalidInput(prefix(shape.name) + "got " + std::to_string(labels.size()) + " part labels for " +
                           std::to_string(faces) + " faces; give one label per face (or None for loose parts)");
    std::vector<std::int64_t> unique(labels.begin(), labels.end());
    std::sort(unique.begin(), unique.end());
    unique.erase(std::unique(unique.begin(), unique.end()), unique.end());
    shape.face_parts.resize(faces);
    for (std::size_t f = 0; f < faces; ++f)
        shape.face_parts[f] = static_cast<int>(std::lower_bound(unique.begin(), unique.end(), labels[f]) - unique.begin());
    shape.part_labels = std::move(unique);
}

Shape make_shape(std::string name, const Eigen::Ref<const RowMatrixX3d>& vertices,
                 std::span<const std::int64_t> indices, std::span<const std::int64_t> offsets,
                 std::span<const std::int64_t> parts) {
    const std::string p = prefix(name);
    if (vertices.rows() == 0) throw InvalidInput(p + "the mesh has no vertices; give a mesh with faces");
    if (vertices.rows() > kMaxCount) throw InvalidInput(p + "more than 2^31-1 vertices are not supported");
    for (Eigen::Index r = 0; r < vertices.rows(); ++r) {
        if (!vertices.row(r).allFinite())
            throw InvalidInput(p + "vertices contain NaN or infinity (first bad vertex: " + std::to_string(r) +
                               "); fix or delete those vertices before morphing");
        if (vertices.row(r).cwiseAbs().maxCoeff() > kMaxCoordinate)
            throw InvalidInput(p + "vertex " + std::to_string(r) + " has a coordinate beyond 1e30, out of the range shape keys "
                               "(float32) can hold once morphed; scale the model down");
    }
    if (offsets.size() < 2)
        throw InvalidInput(p + "the mesh has no faces (" + std::to_string(vertices.rows()) +
                           " vertices only); morphing needs polygons");
    if (offsets.front() != 0) throw InvalidInput(p + "face offsets must start at 0, got " + std::to_string(offsets.front()));
    const auto index_count = static_cast<std::int64_t>(indices.size());
    if (index_count > kMaxCount) throw InvalidInput(p + "more than 2^31-1 face indices");
    if (offsets.back() != index_count)
        throw InvalidInput(p + "the last face offset is " + std::to_string(offsets.back()) + " but there are " +
                           std::to_string(index_count) + " face indices; they must be equal");
    for (std::size_t f = 0; f + 1 < offsets.size(); ++f) {
        // Bounds first, so that the difference below cannot overflow.
        if (offsets[f + 1] < 0 || offsets[f + 1] > index_count)
            throw InvalidInput(p + "face offset " + std::to_string(f + 1) + " is " + std::to_string(offsets[f + 1]) +
                               ", outside [0, " + std::to_string(index_count) + "]");
        if (offsets[f + 1] - offsets[f] < 3)
            throw InvalidInput(p + "face " + std::to_string(f) + " has " + std::to_string(offsets[f + 1] - offsets[f]) +
                               " vertices; every face needs at least 3 (offsets must increase by >= 3)");
    }
    const std::int64_t vertex_count = vertices.rows();
    for (std::size_t i = 0; i < indices.size(); ++i)
        if (indices[i] < 0 || indices[i] >= vertex_count)
            throw InvalidInput(p + "face index " + std::to_string(indices[i]) + " (at position " + std::to_string(i) +
                               ") is out of range for " + std::to_string(vertex_count) + " vertices");

    Shape shape;
    shape.name = std::move(name);
    shape.vertices = vertices;
    shape.face_indices.assign(indices.begin(), indices.end());
    shape.face_offsets.assign(offsets.begin(), offsets.end());
    set_face_parts(shape, parts);
    return shape;
}

double bounding_box_diagonal(const Shape& shape) {
    Vector3 lower = Vector3::Constant(std::numeric_limits<double>::infinity()), upper = -lower;
    for (const int v : shape.face_indices) {
        lower = lower.cwiseMin(shape.vertices.row(v).transpose());
        upper = upper.cwiseMax(shape.vertices.row(v).transpose());
    }
    return shape.face_indices.empty() ? 0.0 : (upper - lower).norm();
}

Triangulation triangulate(const Shape& shape) {
    Triangulation result;
    const int faces = shape.face_count();
    std::size_t count = 0;
    for (int f = 0; f < faces; ++f) count += shape.face_offsets[f + 1] - shape.face_offsets[f] - 2;
    result.triangles.resize(static_cast<Eigen::Index>(count), 3);
    result.face.resize(count);
    Eigen::Index t = 0;
    for (int f = 0; f < faces; ++f) {
        const int begin = shape.face_offsets[f], end = shape.face_offsets[f + 1];
        for (int i = begin + 1; i + 1 < end; ++i, ++t) {
            result.triangles.row(t) << shape.face_indices[begin], shape.face_indices[i], shape.face_indices[i + 1];
            result.face[t] = f;
        }
    }
    return result;
}

std::vector<Part> split_parts(const Shape& shape, const Triangulation& triangulation) {
    std::vector<Part> parts(shape.part_count());
    for (std::size_t t = 0; t < triangulation.face.size(); ++t)
        parts[shape.face_parts[triangulation.face[t]]]
            .triangles.push_back(static_cast<int>(t));
    std::vector<int> stamp(shape.vertex_count(), -1);
    for (std::size_t p = 0; p < parts.size(); ++p) {
        for (const int t : parts[p].triangles)
            for (int k = 0; k < 3; ++k) {
                const int v = triangulation.triangles(t, k);
                if (stamp[v] != static_cast<int>(p)) {
                    stamp[v] = static_cast<int>(p);
                    parts[p].vertices.push_back(v);
                }
            }
        std::sort(parts[p].vertices.begin(), parts[p].vertices.end());
    }
    return parts;
}

}  // namespace shapeblend
