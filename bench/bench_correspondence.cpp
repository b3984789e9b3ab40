/// Engine benchmark of the correspondence engine (cpp/correspondence/, issue 13 items 1 and 4): one call =
/// cross_parameterize(A, B) — features of both shapes, matching, the two orbifold Tutte embeddings, the flow, both
/// vertex maps. Aims (issue 13 item 4, on the 2-core VM): camel ↔ man (9.8 k + 17.5 k vertices) well under 0.5 s,
/// a 25 k + 25 k pair under 0.7 s.
///
/// Counters (per call, averaged): validate_ms, features_ms, matching_ms, embed_ms, flow_ms, map_ms, total_ms (the
/// engine's own stage times); V_a, V_b; features_a, features_b; pairs (matched features, landmarks none here),
/// second_pass (pairs of the geodesic-signature pass); inverted (both layouts, exact predicates: 0 expected);
/// min_area (the smaller smallest layout triangle, of area 2 in all); flow (progress, 1 = every feature reached);
/// residual (largest 3D distance of a matched pair through the maps, × the diagonal); fallbacks (exhaustive point
/// locations, 0 expected).
///
/// Cases:
///   Organic/A_to_B        $SHAPEBLEND_DATA/organic, turned upright in one frame (cow: Y up; camel: Y up, Z along
///                         the body; man, hand as they are); skipped with a note when absent;
///   Models/A_to_B         $SHAPEBLEND_BENCH_MESHES (a folder of OFF files such as CGAL's data/meshes: bull, bear,
///                         triceratops, homer, armadillo, diplodocus …), only when set;
///   Scaling/blob_to_box/V:N  samples.blob() into a subdivided box of about N vertices each (write_samples.py).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "core/shape.h"
#include "correspondence/cross_parameterization.h"
#include "harness.h"

namespace {

using namespace shapeblend::bench;
using shapeblend::Matrix3;
using shapeblend::RowMatrixX3d;
using shapeblend::RowMatrixX3i;

/// A shape as the engine's triangle arrays, turned into the common frame (+z up, +x forward).
struct Surface {
    RowMatrixX3d V;
    RowMatrixX3i T;
};

Matrix3 frame_of(const std::string& name) {
    Matrix3 R = Matrix3::Identity();
    if (name == "cow" || name == "bear" || name == "triceratops" || name == "homer" || name == "diplodocus" ||
        name == "armadillo")
        R << 1, 0, 0, 0, 0, -1, 0, 1, 0;  // Y up
    if (name == "camel") R << 0, 0, 1, 1, 0, 0, 0, 1, 0;  // Y up, Z along the body
    if (name == "bull") R << -1, 0, 0, 0, 0, 1, 0, 1, 0;  // Y up, head along −x
    if (name == "dino") R << 0, -1, 0, 1, 0, 0, 0, 0, 1;  // Z up, head along −y
    return R;
}

const Surface& surface(const std::string& key, const Shape& shape, const std::string& name) {
    static std::map<std::string, Surface> cache;
    auto it = cache.find(key);
    if (it == cache.end()) {
        const shapeblend::Triangulation t = shapeblend::triangulate(shape);
        it = cache.emplace(key, Surface{shape.vertices * frame_of(name).transpose(), t.triangles}).first;
    }
    return it->second;
}

void run(benchmark::State& state, const Surface& a, const Surface& b) {
    shapeblend::CrossParameterization last;
    std::map<std::string, double> sums;
    for (auto _ : state) {
        shapeblend::CrossParameterization r = shapeblend::cross_parameterize(a.V, a.T, b.V, b.T);
        benchmark::DoNotOptimize(r.a_to_b.barycentric.data());
        const auto& t = r.timings;
        for (const auto& [name, ms] : {std::pair{"validate_ms", t.validate_ms}, {"features_ms", t.features_ms},
                                       {"matching_ms", t.matching_ms}, {"embed_ms", t.embed_ms}, {"flow_ms", t.flow_ms},
                                       {"map_ms", t.map_ms}, {"total_ms", t.total_ms}})
            sums[name] += ms;
        last = std::move(r);
    }
    const double n = static_cast<double>(std::max<benchmark::IterationCount>(1, state.iterations()));
    auto& c = state.counters;
    for (const auto& [name, sum] : sums) c[name] = sum / n;
    const auto& d = last.diagnostics;
    c["V_a"] = static_cast<double>(a.V.rows()), c["V_b"] = static_cast<double>(b.V.rows());
    c["features_a"] = static_cast<double>(last.features_a.vertices.size());
    c["features_b"] = static_cast<double>(last.features_b.vertices.size());
    c["pairs"] = static_cast<double>(last.pairs.size());
    double second = 0;
    for (const auto& m : last.pairs) second += m.pass == 2;
    c["second_pass"] = second;
    c["inverted"] = d.layout_a.inverted_triangles + d.layout_b.inverted_triangles;
    c["min_area"] = std::min(d.layout_a.min_area, d.layout_b.min_area);
    c["flow"] = d.flow.progress;
    c["residual"] = d.max_residual;
    c["fallbacks"] = d.fallbacks;
}

template <class Inputs>
void guarded_case(benchmark::State& state, Inputs inputs) {
    shapeblend::bench::guarded(
        state, inputs,
        [](const std::pair<const Surface*, const Surface*>& p) {
            benchmark::DoNotOptimize(shapeblend::cross_parameterize(p.first->V, p.first->T, p.second->V, p.second->T).pairs.size());
        },
        [](benchmark::State& s, const std::pair<const Surface*, const Surface*>& p) { run(s, *p.first, *p.second); });
}

const Shape& model(const std::string& name) {
    const fs::path path = fs::path(env_or("SHAPEBLEND_BENCH_MESHES", "")) / (name + ".off");
    return cached(path.string(), [&] { return read_shape_file(path); });
}

bool register_all() {
    if (organic_data_or_skip()) {
        const std::vector<std::pair<std::string, std::string>> pairs = {
            {"cow", "camel"}, {"camel", "man"}, {"man", "camel"}, {"hand", "cow"}};
        for (const auto& [a, b] : pairs)
            configure(benchmark::RegisterBenchmark(("Organic/" + a + "_to_" + b).c_str(), [a, b](benchmark::State& s) {
                guarded_case(s, [&] {
                    return std::pair(&surface("organic/" + a, organic(a), a), &surface("organic/" + b, organic(b), b));
                });
            }));
    }
    if (!env_or("SHAPEBLEND_BENCH_MESHES", "").empty()) {
        const std::vector<std::pair<std::string, std::string>> pairs = {
            {"bull", "bear"}, {"triceratops", "bull"}, {"homer", "man"}, {"armadillo", "diplodocus"}};
        for (const auto& [a, b] : pairs)
            configure(benchmark::RegisterBenchmark(("Models/" + a + "_to_" + b).c_str(), [a, b](benchmark::State& s) {
                guarded_case(s, [&] {
                    const auto load = [](const std::string& n) -> const Shape& { return n == "man" ? organic(n) : model(n); };
                    return std::pair(&surface("models/" + a, load(a), a), &surface("models/" + b, load(b), b));
                });
            }));
    }
    for (const int n : {4000, 16000, 25000, 64000})
        configure(benchmark::RegisterBenchmark((std::string("Scaling/blob_to_box/V:") += std::to_string(n)).c_str(), [n](benchmark::State& s) {
            guarded_case(s, [n] {
                std::string blob = "blob_", box = "box_";
                blob += std::to_string(n), box += std::to_string(n);
                return std::pair(&surface(blob, sample(blob, 0), blob), &surface(box, sample(box, 0), box));
            });
        }));
    return true;
}

[[maybe_unused]] const bool registered = register_all();

}  // namespace
