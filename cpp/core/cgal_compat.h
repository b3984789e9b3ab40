#pragma once
/// The few CGAL names that differ between CGAL 5.5 (Debian 12) and CGAL 6.0 (Debian 13): the AABB tree's
/// traits and triangle primitive (the *_3 names replace the old ones, whose headers 6.0 deprecates) and
/// the intersection results (boost::variant up to 5.x, std::variant from 6.0).
#include <CGAL/version.h>

#if CGAL_VERSION_MAJOR >= 6
#include <CGAL/AABB_traits_3.h>
#include <CGAL/AABB_triangle_primitive_3.h>

#include <variant>
#else
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_triangle_primitive.h>

#include <boost/variant/get.hpp>
#endif

namespace shapeblend::cgal {

#if CGAL_VERSION_MAJOR >= 6
template <class Kernel, class Primitive>
using AABBTraits = CGAL::AABB_traits_3<Kernel, Primitive>;
template <class Kernel, class Iterator>
using AABBTrianglePrimitive = CGAL::AABB_triangle_primitive_3<Kernel, Iterator>;
#else
template <class Kernel, class Primitive>
using AABBTraits = CGAL::AABB_traits<Kernel, Primitive>;
template <class Kernel, class Iterator>
using AABBTrianglePrimitive = CGAL::AABB_triangle_primitive<Kernel, Iterator>;
#endif

/// The alternative T of an intersection result, or null.
template <class T, class Variant>
const T* get_if(const Variant& result) {
#if CGAL_VERSION_MAJOR >= 6
    return std::get_if<T>(&result);
#else
    return boost::get<T>(&result);
#endif
}

}  // namespace shapeblend::cgal
