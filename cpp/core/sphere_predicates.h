#pragma once
/// The exact orientation predicate of points on the unit sphere, shared by the spherical
/// parameterization and the spherical overlay (../shared/NOTES.md: every decision an orientation
/// of input points, CGAL's filtered exact predicate).
#include <algorithm>
#include <cmath>

#include "core/types.h"

namespace shapeblend {

namespace detail {
/// CGAL's EPICK orientation of (origin, a, b, c): exact on the stored doubles.
int exact_sphere_orientation(const Vector3& a, const Vector3& b, const Vector3& c);
}  // namespace detail

/// Sign of det[a, b, c] = a · (b × c) (+1: a, b, c counter-clockwise seen from outside the sphere),
/// exactly. A static filter first: for coordinates of magnitude ≤ 1 + 1e-12 the rounding error of the
/// double determinant is below 1e-14, so a larger |det| decides; otherwise CGAL's exact predicate.
inline int sphere_orientation(const Vector3& a, const Vector3& b, const Vector3& c) {
    constexpr double kFilter = 1e-13, kBound = 1.0 + 1e-12;
    if (std::max({a.cwiseAbs().maxCoeff(), b.cwiseAbs().maxCoeff(), c.cwiseAbs().maxCoeff()}) <= kBound) {
        const double det = a.dot(b.cross(c));
        if (det > kFilter) return 1;
        if (det < -kFilter) return -1;
    }
    return detail::exact_sphere_orientation(a, b, c);
}

/// det[a, b, c] > 0, exactly (see sphere_orientation).
inline bool positively_oriented(const Vector3& a, const Vector3& b, const Vector3& c) {
    return sphere_orientation(a, b, c) > 0;
}

}  // namespace shapeblend
