#include "core/sphere_predicates.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

namespace shapeblend::detail {

int exact_sphere_orientation(const Vector3& a, const Vector3& b, const Vector3& c) {
    using Point = CGAL::Exact_predicates_inexact_constructions_kernel::Point_3;
    static const Point origin(0, 0, 0);
    return static_cast<int>(
        CGAL::orientation(origin, Point(a.x(), a.y(), a.z()), Point(b.x(), b.y(), b.z()), Point(c.x(), c.y(), c.z())));
}

}  // namespace shapeblend::detail
