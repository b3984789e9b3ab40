#pragma once
/// The engine's input: a polygon mesh with per-face part labels (DESIGN.md "Shape input").
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "core/types.h"

namespace shapeblend {

/// A polygon mesh (n-gons allowed) whose faces are grouped into parts.
struct Shape {
    std::string name;                 ///< used in error messages ("source", an object name, ...)
    RowMatrixX3d vertices;            ///< V: #V×3
    std::vector<int> face_indices;    ///< vertex indices of all polygons, concatenated
    std::vector<int> face_offsets;    ///< #F+1: polygon f is face_indices[offsets[f], offsets[f+1])
    std::vector<int> face_parts;      ///< #F: part of each face, 0..part_labels.size()-1
    std::vector<std::int64_t> part_labels;  ///< #P: the caller's label of each part (ascending)

    int vertex_count() const { return static_cast<int>(vertices.rows()); }
    int face_count() const { return static_cast<int>(face_offsets.size()) - 1; }
    int part_count() const { return static_cast<int>(part_labels.size()); }
};

/// Validates raw arrays and builds a Shape.
/// - vertices: #V×3, finite, |coordinates| ≤ 1e30 (keys are float32); indices/offsets: polygons as flat indices + #F+1 offsets
///   (offsets[0] = 0, every polygon has ≥ 3 vertices, every index in [0, #V)).
/// - parts: #F labels (any integers; they are renumbered 0..P-1 in ascending order), or
///   empty: every face gets part 0 (segment afterwards, e.g. with connected_components).
/// \throws InvalidInput naming `name` and the first offending element.
Shape make_shape(std::string name, const Eigen::Ref<const RowMatrixX3d>& vertices,
                 std::span<const std::int64_t> indices, std::span<const std::int64_t> offsets,
                 std::span<const std::int64_t> parts);

/// Replaces the part labels of `shape` by `labels` (#F, any integers, renumbered).
void set_face_parts(Shape& shape, std::span<const std::int64_t> labels);

/// Length of the diagonal of the bounding box of the vertices the polygons use (vertices no face
/// uses are left out): the size that relative tolerances of the analysis refer to.
double bounding_box_diagonal(const Shape& shape);

/// Fan triangulation of the polygons: triangle t = (p0, pi, pi+1) of face `face[t]`.
struct Triangulation {
    RowMatrixX3i triangles;  ///< #T×3 vertex indices
    std::vector<int> face;   ///< #T: the polygon each triangle comes from
};
Triangulation triangulate(const Shape& shape);

/// The elements of one part.
struct Part {
    std::vector<int> vertices;   ///< global vertex ids used by the part's faces, ascending
    std::vector<int> triangles;  ///< ids into Triangulation::triangles
};
/// Splits the triangulation by part: result[p] holds part p's vertices and triangles.
std::vector<Part> split_parts(const Shape& shape, const Triangulation& triangulation);

}  // namespace shapeblend
