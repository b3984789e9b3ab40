#include "analysis/segmentation.h"

// CGAL 5.5.1's default graph cut (the bundled Boykov-Kolmogorov MaxFlow) is broken: MaxFlow::Graph::clear()
// keeps the previous flow, so every alpha-expansion move after the first is rejected and the result
// collapses to one cluster (the hand and the dumbbell of the tests gave 1 segment for 3..20 clusters).
// CGAL's switch selects its Boost adjacency-list graph cut instead, which is correct; only this file
// instantiates the segmentation, so the switch cannot disagree with another translation unit.
#define CGAL_DO_NOT_USE_BOYKOV_KOLMOGOROV_MAXFLOW_SOFTWARE
// Boost's graph cut trips GCC 12's -Wmaybe-uninitialized at -O3 (false positives inside Boost).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/helpers.h>
#include <CGAL/mesh_segmentation.h>
#pragma GCC diagnostic pop

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <map>
#include <set>
#include <string>
#include <utility>

#include "core/disjoint_sets.h"
#include "core/geometry.h"
#include "core/mesh_topology.h"
#include "core/errors.h"

namespace shapeblend {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;
using Triangle = std::array<std::size_t, 3>;
namespace PMP = CGAL::Polygon_mesh_processing;

// CGAL's SDF defaults.
constexpr double kConeAngle = 2.0 / 3.0 * CGAL_PI;
constexpr std::size_t kRayCount = 25;
constexpr int kMaxPartCount = 64;
// CGAL_NORMALIZATION_ALPHA of CGAL's Surface_mesh_segmentation.h (#undef'd at its end): the
// log-normalization of the SDF values before clustering.
constexpr double kLogAlpha = 5.0;

std::string prefix(const std::string& name) { return name.empty() ? std::string("shape: ") : name + ": "; }

const char* const kAdvice = "use loose parts, materials or vertex groups as parts instead";

std::uint64_t edge_key(int a, int b) {
    const auto lo = static_cast<std::uint64_t>(std::min(a, b)), hi = static_cast<std::uint64_t>(std::max(a, b));
    return lo << 32 | hi;
}

/// Refuses triangle soups that are no oriented 2-manifold and re-orients consistently where that is
/// enough (CGAL's orient_polygon_soup). \throws Unsupported naming the problem.
void make_manifold_soup(const Shape& shape, std::vector<Triangle>& triangles) {
    if (PMP::is_polygon_soup_a_polygon_mesh(triangles)) return;
    const std::string p = prefix(shape.name);

    RowMatrixX3i T(static_cast<Eigen::Index>(triangles.size()), 3);
    for (std::size_t t = 0; t < triangles.size(); ++t)
        for (int k = 0; k < 3; ++k) T(static_cast<Eigen::Index>(t), k) = static_cast<int>(triangles[t][static_cast<std::size_t>(k)]);
    const ManifoldDefect defect = find_manifold_defect(T, shape.vertex_count(), false);
    if (defect.kind == ManifoldDefect::Kind::NonManifoldEdge)
        throw Unsupported(p + "the mesh has non-manifold edges (" + std::to_string(defect.count) +
                          " edges shared by more than two faces, e.g. between vertices " + std::to_string(defect.a) +
                          " and " + std::to_string(defect.b) +
                          "), which the automatic segmentation cannot handle; " + kAdvice +
                          ", or make the mesh manifold (Blender: Select > All by Trait > Non Manifold)");

    std::vector<Point> points(static_cast<std::size_t>(shape.vertex_count()));
    for (int v = 0; v < shape.vertex_count(); ++v)
        points[static_cast<std::size_t>(v)] = Point(shape.vertices(v, 0), shape.vertices(v, 1), shape.vertices(v, 2));
    std::vector<Triangle> oriented = triangles;
    const std::size_t before = points.size();
    if (!PMP::orient_polygon_soup(points, oriented) || points.size() != before)
        throw Unsupported(p + "the mesh has non-manifold vertices (faces meeting only at a vertex) or cannot be "
                          "oriented consistently (" + std::to_string(points.size() - before) +
                          " vertices would have to be split), which the automatic segmentation cannot handle; " + kAdvice +
                          ", or make the mesh manifold (Blender: Select > All by Trait > Non Manifold)");
    triangles = std::move(oriented);  // same triangles, some reversed, so that neighbours agree
}

Mesh build_mesh(const Shape& shape, const std::vector<Triangle>& triangles) {
    Mesh mesh;
    mesh.reserve(static_cast<Mesh::size_type>(shape.vertex_count()), static_cast<Mesh::size_type>(3 * triangles.size()),
                 static_cast<Mesh::size_type>(triangles.size()));
    for (int v = 0; v < shape.vertex_count(); ++v)
        mesh.add_vertex(Point(shape.vertices(v, 0), shape.vertices(v, 1), shape.vertices(v, 2)));
    for (const Triangle& t : triangles)
        if (mesh.add_face(Mesh::Vertex_index(static_cast<Mesh::size_type>(t[0])),
                          Mesh::Vertex_index(static_cast<Mesh::size_type>(t[1])),
                          Mesh::Vertex_index(static_cast<Mesh::size_type>(t[2]))) == Mesh::null_face())
            throw Unsupported(prefix(shape.name) + "CGAL cannot build a 2-manifold surface from the mesh (non-manifold "
                              "vertices or edges); " + kAdvice);
    return mesh;
}

using SdfMap = Mesh::Property_map<Mesh::Face_index, double>;

/// Raw SDF values (CGAL's `sdf_values` without post-processing) of every face of `mesh` into `sdf`,
/// -1 where no ray found the opposite side. CGAL leaves zero-area faces out of its ray casting (they
/// get -1, and the post-processing fills them from their neighbours). Returns whether any face got a
/// value.
bool raw_sdf_values(const Mesh& mesh, SdfMap sdf) {
    const bool any_surface = std::any_of(mesh.faces().begin(), mesh.faces().end(), [&](Mesh::Face_index f) {
        const auto h = mesh.halfedge(f);
        return !CGAL::collinear(mesh.point(mesh.source(h)), mesh.point(mesh.target(h)), mesh.point(mesh.target(mesh.next(h))));
    });
    if (!any_surface) return false;  // CGAL's AABB tree would be empty
    CGAL::sdf_values(mesh, sdf, kConeAngle, kRayCount, false);
    return std::any_of(mesh.faces().begin(), mesh.faces().end(), [&](Mesh::Face_index f) { return sdf[f] >= 0.0; });
}

/// Segment id of every face of `mesh` in face order (connected regions of one SDF cluster).
std::vector<std::size_t> segment_mesh(const Shape& shape, Mesh& mesh, const SdfSegmentationOptions& options) {
    SdfMap sdf = mesh.add_property_map<Mesh::Face_index, double>("f:sdf", -1.0).first;
    if (!raw_sdf_values(mesh, sdf))
        throw Unsupported(prefix(shape.name) + "no face sees the opposite side of the surface along its inward normal "
                          "(a flat or open mesh), so the shape diameter function is undefined; the automatic segmentation "
                          "needs closed volumes: " + kAdvice);
    CGAL::sdf_values_postprocessing(mesh, sdf);  // fills -1 from neighbours, smooths, normalizes to [0, 1]

    // CGAL's k-means++ needs at least as many distinct values as clusters, in the log-normalized space it
    // clusters (Surface_mesh_segmentation::log_normalize_sdf_values); with fewer it would index past its data.
    std::vector<double> distinct;
    distinct.reserve(mesh.number_of_faces());
    for (const Mesh::Face_index f : mesh.faces())
        distinct.push_back(std::log(sdf[f] * kLogAlpha + 1.0) / std::log(kLogAlpha + 1.0));
    std::sort(distinct.begin(), distinct.end());
    const auto distinct_count = static_cast<std::size_t>(std::unique(distinct.begin(), distinct.end()) - distinct.begin());
    const std::size_t clusters = std::min(static_cast<std::size_t>(options.part_count), distinct_count);

    std::vector<std::size_t> segments(mesh.number_of_faces(), 0);
    if (clusters <= 1) return segments;  // one cluster: the caller splits it into connected regions
    auto segment_map = mesh.add_property_map<Mesh::Face_index, std::size_t>("f:segment", 0).first;
    try {
        CGAL::segmentation_from_sdf_values(mesh, sdf, segment_map, clusters, options.smoothing_lambda, false);
    } catch (const CGAL::Failure_exception& e) {
        throw Unsupported(prefix(shape.name) + "CGAL's SDF segmentation failed (" + e.message() + ") with " +
                          std::to_string(clusters) + " parts; try a smaller part count, or " + kAdvice);
    }
    std::size_t i = 0;
    for (const Mesh::Face_index f : mesh.faces()) segments[i++] = segment_map[f];
    return segments;
}

/// The SDF clusters fall apart into more connected regions than clusters (the man of the tests: 6
/// clusters, 25 regions: eyes, ears, hands, feet). While there are more regions than `part_count`,
/// the smallest region by area joins the neighbour it shares the longest boundary with, so small
/// pieces go to the limb they sit on and the result has `part_count` parts where the surface is
/// connected (regions of separate pieces of surface cannot join). `sets` holds the regions (over
/// polygons) and receives the merges; `neighbours` are polygon pairs across an edge.
void merge_smallest_regions(const Shape& shape, const Triangulation& triangulation,
                            const std::vector<std::pair<int, int>>& neighbours, int part_count, DisjointSets& sets) {
    const int face_count = shape.face_count();
    std::vector<double> area(static_cast<std::size_t>(face_count), 0.0);
    for (Eigen::Index t = 0; t < triangulation.triangles.rows(); ++t)
        area[static_cast<std::size_t>(triangulation.face[static_cast<std::size_t>(t)])] +=
            triangle_area(shape.vertices, triangulation.triangles, t);
    std::map<int, double> region_area;  // root -> area
    for (int f = 0; f < face_count; ++f) region_area[sets.find(f)] += area[static_cast<std::size_t>(f)];
    if (static_cast<int>(region_area.size()) <= part_count) return;
    // Boundary length between regions: the polygons of a neighbour pair share an edge; its length is
    // that of the shortest side of the pair's first polygon that the second polygon also has.
    auto shared_edge_length = [&](int f, int g) {
        const int begin = shape.face_offsets[f], end = shape.face_offsets[f + 1];
        const int gbegin = shape.face_offsets[g], gend = shape.face_offsets[g + 1];
        double best = 0.0;
        for (int i = begin; i < end; ++i) {
            const int a = shape.face_indices[i], b = shape.face_indices[i + 1 < end ? i + 1 : begin];
            for (int j = gbegin; j < gend; ++j) {
                const int c = shape.face_indices[j], d = shape.face_indices[j + 1 < gend ? j + 1 : gbegin];
                if ((a == d && b == c) || (a == c && b == d))
                    best = std::max(best, (shape.vertices.row(a) - shape.vertices.row(b)).norm());
            }
        }
        return best;
    };
    std::map<std::pair<int, int>, double> boundary;  // (root, root), first < second -> length
    for (const auto& [f, g] : neighbours) {
        const int a = sets.find(f), b = sets.find(g);
        if (a != b) boundary[{std::min(a, b), std::max(a, b)}] += shared_edge_length(f, g);
    }
    std::map<int, std::map<int, double>> touching;  // root -> {neighbour root -> length}
    for (const auto& [pair, length] : boundary) {
        touching[pair.first][pair.second] += length;
        touching[pair.second][pair.first] += length;
    }
    std::set<std::pair<double, int>> by_area;  // regions that can merge, smallest first
    for (const auto& [root, a] : region_area)
        if (touching.count(root)) by_area.emplace(a, root);
    int count = static_cast<int>(region_area.size());
    while (count > part_count && !by_area.empty()) {
        const int small = by_area.begin()->second;
        by_area.erase(by_area.begin());
        std::map<int, double>& around = touching[small];
        const int into = std::max_element(around.begin(), around.end(), [](const auto& x, const auto& y) {
                             return x.second < y.second || (x.second == y.second && x.first > y.first);
                         })->first;
        by_area.erase({region_area[into], into});
        sets.unite(small, into);
        const int root = sets.find(small), gone = root == small ? into : small;
        region_area[root] = region_area[small] + region_area[into];
        region_area.erase(gone);
        std::map<int, double> merged = std::move(touching[small]);
        for (const auto& [n, length] : touching[into]) merged[n] += length;
        touching.erase(small), touching.erase(into);
        merged.erase(small), merged.erase(into);
        for (const auto& [n, length] : merged) {
            std::map<int, double>& theirs = touching[n];
            theirs.erase(small), theirs.erase(into);
            theirs[root] = length;
        }
        if (!merged.empty()) {
            touching[root] = std::move(merged);
            by_area.emplace(region_area[root], root);
        }
        --count;
    }
}

}  // namespace

std::vector<std::int64_t> sdf_segmentation(const Shape& shape, const SdfSegmentationOptions& options) {
    const std::string p = prefix(shape.name);
    if (options.part_count < 1 || options.part_count > kMaxPartCount)
        throw InvalidInput(p + "part_count must be in [1, " + std::to_string(kMaxPartCount) + "], got " +
                           std::to_string(options.part_count));
    if (!(options.smoothing_lambda >= 0.0 && options.smoothing_lambda <= 1.0))
        throw InvalidInput(p + "smoothing_lambda must be in [0, 1] (CGAL's default 0.26), got " +
                           std::to_string(options.smoothing_lambda));
    const int face_count = shape.face_count();
    if (face_count <= 0) return {};

    // Fan triangles; those repeating a vertex index (a polygon with a doubled corner) have no surface.
    const Triangulation triangulation = triangulate(shape);
    std::vector<Triangle> triangles;
    std::vector<int> triangle_face;
    triangles.reserve(triangulation.face.size());
    triangle_face.reserve(triangulation.face.size());
    for (Eigen::Index t = 0; t < triangulation.triangles.rows(); ++t) {
        const int a = triangulation.triangles(t, 0), b = triangulation.triangles(t, 1), c = triangulation.triangles(t, 2);
        if (a == b || b == c || a == c) continue;
        triangles.push_back({static_cast<std::size_t>(a), static_cast<std::size_t>(b), static_cast<std::size_t>(c)});
        triangle_face.push_back(triangulation.face[static_cast<std::size_t>(t)]);
    }

    std::vector<std::size_t> triangle_segment;
    if (!triangles.empty()) {
        make_manifold_soup(shape, triangles);
        Mesh mesh = build_mesh(shape, triangles);
        if (options.part_count == 1) {
            triangle_segment.assign(triangles.size(), 0);  // one cluster: its connected regions, no SDF needed
        } else {
            // SDF casts its rays against the normal: closed components are turned outward (Blender's
            // convention, but a flipped import would otherwise measure the outside). Face ids are kept.
            if (CGAL::is_closed(mesh)) PMP::orient(mesh);
            triangle_segment = segment_mesh(shape, mesh, options);
        }
    }

    // A polygon takes the segment most of its triangles get (ties: the smaller id); -1 if it has none.
    std::vector<std::int64_t> label(static_cast<std::size_t>(face_count), -1);
    {
        std::vector<std::pair<int, std::size_t>> votes(triangle_face.size());
        for (std::size_t t = 0; t < votes.size(); ++t) votes[t] = {triangle_face[t], triangle_segment[t]};
        std::sort(votes.begin(), votes.end());
        for (std::size_t i = 0; i < votes.size();) {  // runs of one polygon, inside them runs of one segment
            const auto face = static_cast<std::size_t>(votes[i].first);
            std::size_t best = 0;
            for (; i < votes.size() && static_cast<std::size_t>(votes[i].first) == face;) {
                std::size_t k = i;
                while (k < votes.size() && votes[k] == votes[i]) ++k;
                if (k - i > best) best = k - i, label[face] = static_cast<std::int64_t>(votes[i].second);
                i = k;
            }
        }
    }

    // Polygon adjacency over shared edges.
    std::vector<std::pair<std::uint64_t, int>> edges;
    edges.reserve(shape.face_indices.size());
    for (int f = 0; f < face_count; ++f) {
        const int begin = shape.face_offsets[f], end = shape.face_offsets[f + 1];
        for (int i = begin; i < end; ++i) {
            const int a = shape.face_indices[i], b = shape.face_indices[i + 1 < end ? i + 1 : begin];
            if (a != b) edges.emplace_back(edge_key(a, b), f);
        }
    }
    std::sort(edges.begin(), edges.end());
    std::vector<std::pair<int, int>> neighbours;  // consecutive polygons of one edge
    for (std::size_t i = 0; i < edges.size();) {
        std::size_t j = i + 1;
        while (j < edges.size() && edges[j].first == edges[i].first) {
            if (edges[j].second != edges[j - 1].second) neighbours.emplace_back(edges[j - 1].second, edges[j].second);
            ++j;
        }
        i = j;
    }
    // Polygons without a surface triangle join an edge-neighbour's segment.
    for (bool changed = true; changed;) {
        changed = false;
        for (const auto& [a, b] : neighbours) {
            std::int64_t &la = label[static_cast<std::size_t>(a)], &lb = label[static_cast<std::size_t>(b)];
            if ((la < 0) != (lb < 0)) {
                (la < 0 ? la : lb) = std::max(la, lb);
                changed = true;
            }
        }
    }
    // Connected regions of one segment (a polygon's majority can cut a triangle-level region).
    DisjointSets sets(static_cast<std::size_t>(face_count));
    for (const auto& [a, b] : neighbours)
        if (label[static_cast<std::size_t>(a)] == label[static_cast<std::size_t>(b)]) sets.unite(a, b);
    merge_smallest_regions(shape, triangulation, neighbours, options.part_count, sets);
    // Numbered 0.. in order of their first face.
    std::vector<std::int64_t> region_of_root(static_cast<std::size_t>(face_count), -1);
    std::vector<std::int64_t> result(static_cast<std::size_t>(face_count));
    std::int64_t next = 0;
    for (int f = 0; f < face_count; ++f) {
        std::int64_t& region = region_of_root[static_cast<std::size_t>(sets.find(f))];
        if (region < 0) region = next++;
        result[static_cast<std::size_t>(f)] = region;
    }
    return result;
}

}  // namespace shapeblend
