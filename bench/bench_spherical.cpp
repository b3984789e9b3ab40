/// Engine benchmark of seed 000's spherical part blend (morph_spherical, §5.2), against the
/// paper's figure (§7): the plane pair of Fig. 10 row 3 (7 and 11 parts, about 710 and 560 vertices
/// per part) took 170 s with the second method, of which 170 s part blending, 110 ms matching and
/// 190 ms re-linking; "if the average vertex number per part of the input exceeds 2000, the
/// blending time by the second algorithm would increase heavily".
///
/// The measured unit is one whole-sequence call with K = 6 keys (w = 0, 0.2, ..., 1), inputs read
/// before the timed loop, one untimed warm-up call per case. Counters (per call, averaged):
///   prep_ms, match_ms, param_ms (both parts' parameterizations, the two in parallel), overlay_ms,
///   relink_ms, keys_ms, total_ms — the engine's own report (SphericalBlendReport::ms_*);
///   V_src, V_tgt — input vertices; V_c — output vertices (all M_c plus kept parts); crossings;
///   inverted — inverted triangles of all embeddings and M_c (0 expected); pairs; fallbacks;
///   paper_ms = 170 000 and x_paper = paper_ms / total_ms on the paper-sized case.
///
/// Cases:
///   PaperPair/...            samples.plane_pair() as in bench_vertex_blend;
///   Organic/A_to_B           $SHAPEBLEND_DATA/organic (closed genus-0 single-piece models), skipped
///                            with a note when absent;
///   Scaling/blob_to_box/V:N  samples.blob() into a subdivided box, about N vertices each
///                            (write_samples.py), N = 1 000 ... 100 000.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "harness.h"
#include "spherical/spherical_blend.h"

namespace {

using namespace shapeblend::bench;

constexpr double kPaperTotalMs = 170000.0;  // seed 000 §7, second method, the plane pair
const std::vector<double> kWeights = {0.0, 0.2, 0.4, 0.6, 0.8, 1.0};

shapeblend::SphericalBlendOptions options_of() {
    shapeblend::SphericalBlendOptions options;
    options.weights = kWeights;
    return options;
}

void run_morph(benchmark::State& state, const Shape& source, const Shape& target, bool paper) {
    const shapeblend::SphericalBlendOptions options = options_of();
    const shapeblend::SphericalBlendResult last = measure(
        state, [&] { return shapeblend::morph_spherical(source, target, options); },
        [](const shapeblend::SphericalBlendReport& r) {
            return std::vector<std::pair<const char*, double>>{
                {"prep_ms", r.ms_preprocess}, {"match_ms", r.ms_match}, {"param_ms", r.ms_parameterize},
                {"overlay_ms", r.ms_overlay}, {"relink_ms", r.ms_relink}, {"keys_ms", r.ms_keys}, {"total_ms", r.ms_total}};
        });
    auto& c = state.counters;
    c["V_src"] = source.vertex_count(), c["V_tgt"] = target.vertex_count();
    c["V_c"] = last.sequence.vertex_count;
    double crossings = 0, inverted = 0, fallbacks = 0;
    for (const auto& p : last.report.pairs) {
        crossings += p.crossings, fallbacks += p.vertex_blend;
        inverted += p.source_inverted + p.target_inverted + p.combined_inverted;
    }
    c["crossings"] = crossings, c["inverted"] = inverted, c["fallbacks"] = fallbacks;
    c["pairs"] = static_cast<double>(last.report.pairs.size());
    if (paper) paper_counters(state, kPaperTotalMs);
}

template <class Inputs>
void guarded(benchmark::State& state, Inputs inputs, bool paper) {
    shapeblend::bench::guarded(
        state, inputs,
        [](const std::pair<const Shape*, const Shape*>& pair) {
            benchmark::DoNotOptimize(shapeblend::morph_spherical(*pair.first, *pair.second, options_of()).sequence.keys.data());
        },
        [paper](benchmark::State& s, const std::pair<const Shape*, const Shape*>& pair) {
            run_morph(s, *pair.first, *pair.second, paper);
        });
}

bool register_all() {
    configure(benchmark::RegisterBenchmark("PaperPair/light_plane_to_airliner/paper:170s", [](benchmark::State& s) {
        guarded(s, [] { return std::pair(&sample("light_plane", 0), &sample("airliner", 0)); }, true);
    }));
    configure(benchmark::RegisterBenchmark("PaperPair/airliner_to_light_plane/paper:170s", [](benchmark::State& s) {
        guarded(s, [] { return std::pair(&sample("airliner", 0), &sample("light_plane", 0)); }, true);
    }));

    if (organic_data_or_skip()) {
        const std::vector<std::pair<std::string, std::string>> pairs = {
            {"hand", "cow"}, {"cow", "camel"}, {"camel", "man"}, {"man", "camel"}};
        for (const auto& [a, b] : pairs)
            configure(benchmark::RegisterBenchmark(("Organic/" + a + "_to_" + b).c_str(), [a, b](benchmark::State& s) {
                guarded(s, [&] { return std::pair(&organic(a), &organic(b)); }, false);
            }));
    }

    for (const int n : {1000, 4000, 16000, 64000, 100000})
        configure(benchmark::RegisterBenchmark((std::string("Scaling/blob_to_box/V:") += std::to_string(n)).c_str(), [n](benchmark::State& s) {
            guarded(s, [n] {
                std::string blob = "blob_", box = "box_";  // (not "_" + to_string: GCC 12's -Wrestrict false positive)
                blob += std::to_string(n), box += std::to_string(n);
                return std::pair(&sample(blob, 0), &sample(box, 0));
            }, false);
        }));
    return true;
}

[[maybe_unused]] const bool registered = register_all();

}  // namespace
