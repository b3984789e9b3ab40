#pragma once
/// Reading meshes from files, for scripts, tests and benchmarks (Blender has its own importers).
#include <cstdint>
#include <string>
#include <vector>

#include "core/types.h"

namespace shapeblend {

/// Raw arrays of a mesh file, ready for make_shape.
struct MeshFile {
    RowMatrixX3d vertices;                ///< #V×3
    std::vector<std::int64_t> indices;    ///< polygon vertex indices, flat
    std::vector<std::int64_t> offsets;    ///< #F+1
    std::vector<std::int64_t> parts;      ///< #F: OBJ `o`/`g` group of each face; all 0 for other formats
    std::vector<std::string> part_names;  ///< one per group
};

/// Wavefront OBJ (keeps `o`/`g` groups as parts, n-gons, negative indices) and OFF are read by
/// our own readers as polygon soups (non-manifold faces kept); PLY, STL and OM by OpenMesh, whose
/// half-edge mesh cannot hold non-manifold faces (STL vertices are welded by position; a PLY whose
/// counts change on reading is refused). \throws InvalidInput when the file cannot be read.
MeshFile read_mesh_file(const std::string& path);

}  // namespace shapeblend
