#pragma once
/// The key shapes of 2D contour blending (seed 002 §2.1): per key a set of closed polygonal
/// contours (loops) in the x–y plane, outer boundaries and holes, checked and oriented.
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace shapeblend {

/// One closed contour: #n×2 float64 vertices in order, the closing edge (n−1 → 0) implied.
using Contour = Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>;

/// One key shape (an S-mesh of §2.1, or a topological key-shape): its loops, and optionally per
/// loop one sharpness flag per vertex (§2.4.2; an empty list = no sharp vertex on that loop).
struct ContourKey {
    std::vector<Contour> loops;
    std::vector<std::vector<std::uint8_t>> sharp;
};

/// Twice the signed area of a loop (> 0: counter-clockwise).
double twice_signed_area(const Contour& loop);

/// Nesting depth of every loop of a set: how many other loops enclose it (CGAL's exact
/// point-in-polygon test on its first vertex). Even: an outer boundary, odd: a hole.
std::vector<int> nesting_depths(const std::vector<Contour>& loops);

/// Reverses loops so that outer boundaries (even depth) run counter-clockwise and holes (odd
/// depth) clockwise, the orientation every output of this folder has. Returns which were reversed.
std::vector<bool> orient_by_nesting(std::vector<Contour>& loops);

/// \throws InvalidInput (naming key and loop) for a loop with fewer than 3 vertices, a non-finite
/// coordinate, a zero-length edge, a (near) zero area, a self-intersection (CGAL is_simple_2), two
/// loops of the key that cross or touch, or a sharpness list whose size is not the loop's.
void check_contour_key(const ContourKey& key, int key_index);

}  // namespace shapeblend
