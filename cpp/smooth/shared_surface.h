#pragma once
/// One connectivity for every key shape of the smooth blend (the role of seed 002's TS-meshes,
/// §2.2): the overlay of all their foldover-free spherical embeddings, chained key by key
/// (spherical_overlay of the overlay so far with the next key's sphere). Every key shape lies on
/// it exactly: each shared vertex is located in each key mesh by barycentric coordinates, and
/// each shared triangle lies inside one triangle of each key mesh.
#include <vector>

#include "core/types.h"
#include "spherical/spherical_overlay.h"

namespace shapeblend {

/// A key shape's spherical embedding, in the frame shared by all keys.
struct KeySphere {
    const RowMatrixX3d& sphere;                ///< #v×3 unit vectors (fold-free, counter-clockwise)
    const RowMatrixX3i& triangles;             ///< #t×3
    int same_as = -1;                          ///< an earlier key with this very mesh (located like it, no overlay)
};

struct SharedSurface {
    RowMatrixX3d sphere;                           ///< #V×3 unit vectors
    RowMatrixX3i triangles;                        ///< #T×3 (counter-clockwise on the sphere)
    std::vector<std::vector<OverlayLocation>> located; ///< [key][vertex]: in that key mesh (weights of a triangle's corners)
    std::vector<std::vector<int>> containing;      ///< [key][triangle]: the key triangle holding it
    std::vector<int> origin_key, origin_vertex;    ///< #V: the key vertex a shared vertex is, or -1/-1
    int crossings = 0;                             ///< vertices where edges of two keys cross
    int inverted_triangles = 0;                    ///< summed over the overlays (0 expected, exact checks)
    bool rotated = false;                          ///< an overlay escaped a coincidence by a tiny rotation
    double overlay_ms = 0;

    /// #V×3 positions of the shared vertices on key `key`'s mesh with vertices X (#v×3).
    RowMatrixX3d positions_on(int key, const RowMatrixX3d& X, const RowMatrixX3i& T) const;
};

/// Chains spherical_overlay over keys 0, 1, … n−1 (n ≥ 1); a key `same_as` an earlier one takes its
/// locations (so a chain returning to a shape returns to the same positions). Cost and size grow with every key:
/// the overlay of two meshes has about as many vertices as both plus their edge crossings.
/// \throws what spherical_overlay throws (InvalidInput for embeddings that are not fold-free).
SharedSurface share_surface(const std::vector<KeySphere>& keys, const OverlayOptions& options = {});

}  // namespace shapeblend
