#pragma once
/// The benchmarks' inputs: the sample OBJ files written at build time (write_samples.py), the real
/// models of $SHAPEBLEND_DATA (default ../shared/data), subdivision for size scaling. Inputs are
/// built once per process, outside every timed loop.
#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "core/mesh_file.h"
#include "core/shape.h"

namespace shapeblend::bench {

using shapeblend::Shape;
namespace fs = std::filesystem;

inline std::string env_or(const char* name, const std::string& fallback) {
    const char* value = std::getenv(name);
    return value && *value ? std::string(value) : fallback;
}

inline fs::path samples_dir() { return env_or("SHAPEBLEND_BENCH_SAMPLES", SHAPEBLEND_BENCH_SAMPLES_DIR); }
inline fs::path data_dir() {
    return fs::path(env_or("SHAPEBLEND_DATA", (fs::path(SHAPEBLEND_SOURCE_DIR) / ".." / "shared" / "data").string()))
        .lexically_normal();
}

inline Shape read_shape_file(const fs::path& path) {
    const shapeblend::MeshFile file = shapeblend::read_mesh_file(path.string());
    return shapeblend::make_shape(path.stem().string(), file.vertices, file.indices, file.offsets, file.parts);
}

/// Every n-gon split into n quads (corner, next edge's midpoint, centroid, previous edge's
/// midpoint), winding and part labels kept, edge midpoints shared: #V + #E + #F vertices.
inline Shape subdivide(const Shape& shape) {
    std::vector<double> xyz(shape.vertices.data(), shape.vertices.data() + shape.vertices.size());
    const auto add_vertex = [&](const shapeblend::Vector3& p) {
        xyz.insert(xyz.end(), {p.x(), p.y(), p.z()});
        return static_cast<std::int64_t>(xyz.size() / 3 - 1);
    };
    const auto at = [&](std::int64_t v) { return shapeblend::Vector3(xyz[3 * v], xyz[3 * v + 1], xyz[3 * v + 2]); };
    std::unordered_map<std::uint64_t, std::int64_t> midpoints;
    const auto midpoint = [&](std::int64_t a, std::int64_t b) {
        const auto key = (static_cast<std::uint64_t>(std::min(a, b)) << 32) | static_cast<std::uint64_t>(std::max(a, b));
        const auto found = midpoints.find(key);
        if (found != midpoints.end()) return found->second;
        const std::int64_t m = add_vertex(0.5 * (at(a) + at(b)));
        midpoints.emplace(key, m);
        return m;
    };
    std::vector<std::int64_t> indices, offsets{0}, parts;
    for (int f = 0; f < shape.face_count(); ++f) {
        const int begin = shape.face_offsets[f], n = shape.face_offsets[f + 1] - begin;
        shapeblend::Vector3 centre = shapeblend::Vector3::Zero();
        for (int i = 0; i < n; ++i) centre += at(shape.face_indices[begin + i]);
        const std::int64_t c = add_vertex(centre / n);
        std::vector<std::int64_t> mid(static_cast<std::size_t>(n));
        for (int i = 0; i < n; ++i) mid[i] = midpoint(shape.face_indices[begin + i], shape.face_indices[begin + (i + 1) % n]);
        for (int i = 0; i < n; ++i) {
            indices.insert(indices.end(), {shape.face_indices[begin + i], mid[i], c, mid[(i + n - 1) % n]});
            offsets.push_back(static_cast<std::int64_t>(indices.size()));
            parts.push_back(shape.part_labels[shape.face_parts[f]]);
        }
    }
    const Eigen::Map<const shapeblend::RowMatrixX3d> vertices(xyz.data(), static_cast<Eigen::Index>(xyz.size() / 3), 3);
    return shapeblend::make_shape(shape.name, vertices, indices, offsets, parts);
}

/// Inputs are built once per process (outside every timed loop) and shared by the cases.
inline const Shape& cached(const std::string& key, const std::function<Shape()>& make) {
    static std::map<std::string, std::unique_ptr<Shape>> cache;
    auto& slot = cache[key];
    if (!slot) slot = std::make_unique<Shape>(make());
    return *slot;
}

inline const Shape& sample(const std::string& name, int levels) {
    if (levels == 0) return cached(name, [&] { return read_shape_file(samples_dir() / (name + ".obj")); });
    return cached(name + "/" + std::to_string(levels), [&] { return subdivide(sample(name, levels - 1)); });
}

inline const Shape& plane(const std::string& name) {
    const fs::path path = data_dir() / "planes" / (name + ".obj");
    return cached(path.string(), [&] { return read_shape_file(path); });
}

/// `copies` of the sample `name` (subdivided `levels` times) in rows of eight, 50 × 45 units apart
/// (mirror-symmetric as a whole), each copy's parts its own.
inline const Shape& fleet(const std::string& name, int copies, int levels) {
    return cached("fleet/" + name + "/" + std::to_string(copies) + "/" + std::to_string(levels), [&] {
        const Shape& one = sample(name, levels);
        std::vector<double> xyz;
        std::vector<std::int64_t> indices, offsets{0}, parts;
        const int rows = (copies + 7) / 8;
        for (int c = 0; c < copies; ++c) {
            const double x = 50.0 * (c / 8 - 0.5 * (rows - 1)), z = 45.0 * (c % 8 - 0.5 * (std::min(copies, 8) - 1));
            const auto base = static_cast<std::int64_t>(xyz.size() / 3);
            for (Eigen::Index v = 0; v < one.vertices.rows(); ++v)
                xyz.insert(xyz.end(), {one.vertices(v, 0) + x, one.vertices(v, 1), one.vertices(v, 2) + z});
            for (int f = 0; f < one.face_count(); ++f) {
                for (int i = one.face_offsets[f]; i < one.face_offsets[f + 1]; ++i) indices.push_back(base + one.face_indices[i]);
                offsets.push_back(static_cast<std::int64_t>(indices.size()));
                parts.push_back(c * one.part_count() + one.face_parts[f]);
            }
        }
        const Eigen::Map<const RowMatrixX3d> V(xyz.data(), static_cast<Eigen::Index>(xyz.size() / 3), 3);
        return make_shape(name + " fleet", V, indices, offsets, parts);
    });
}

}  // namespace shapeblend::bench
