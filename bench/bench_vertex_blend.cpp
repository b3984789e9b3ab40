/// Engine benchmark of seed 000's vertex-correspondence morph (morph_vertex_blend), against the
/// paper's own figure (§7): a plane pair of 7 and 11 parts with about 710 and 560 vertices per part,
/// one variation sequence of 4 in-betweens in 970 ms = 90 ms part matching + 630 ms part blending
/// + 70 ms part re-linking.
///
/// The measured unit is one whole-sequence call with K = 6 keys (w = 0, 0.2, ..., 1: the source,
/// 4 in-betweens and the w = 1 key), as the paper times "a variation sequence". Inputs are read
/// and built before the timed loop, and each case makes one untimed warm-up call. Counters (per
/// call, averaged over the iterations):
///   prep_ms, match_ms, corr_ms, relink_ms, keys_ms, total_ms — the engine's own report
///     (VertexBlendReport::ms_*); total_ms also holds the checks and output assembly;
///   V_src, V_tgt, P_src, P_tgt — vertex and part counts; pairs — matched part pairs;
///   paper_ms = 970 and x_paper = paper_ms / total_ms on the paper-sized case.
/// The paper's "part blending" corresponds to corr_ms + keys_ms here.
///
/// Cases:
///   PaperPair/...      samples.plane_pair() (7-part light plane ≈5 000 vertices, 11-part airliner
///                      ≈6 200 vertices), read from the OBJ files that write_samples.py wrote at
///                      build time (SHAPEBLEND_BENCH_SAMPLES overrides their folder);
///   Planes/A_to_B      the real models of $SHAPEBLEND_DATA/planes (default: ../shared/data next to
///                      the repository), skipped with a note when the folder is absent;
///                      SHAPEBLEND_BENCH_ALL_PAIRS=1 runs all ordered pairs instead of the chosen ones;
///   Scaling/subdiv:L   the sample pair with every polygon split into quads L times (×≈4 vertices
///                      per level; the geometry is unchanged).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "harness.h"
#include "morph/vertex_blend.h"

namespace {

using namespace shapeblend::bench;

// Seed 000 §7, first method, the plane pair of Fig. 10 row 3.
// (its 90 + 630 + 70 ms of matching, blending and re-linking are compared in run.sh's summary)
constexpr double kPaperTotalMs = 970.0;
const std::vector<double> kWeights = {0.0, 0.2, 0.4, 0.6, 0.8, 1.0};  // K = 6: 4 in-betweens

/// The measured unit: one whole-sequence morph, K = 6 keys, the engine's defaults otherwise.
void run_morph(benchmark::State& state, const Shape& source, const Shape& target, bool paper) {
    shapeblend::VertexBlendOptions options;
    options.weights = kWeights;
    const shapeblend::VertexBlendResult last = measure(
        state, [&] { return shapeblend::morph_vertex_blend(source, target, options); },
        [](const shapeblend::VertexBlendReport& r) {
            return std::vector<std::pair<const char*, double>>{
                {"prep_ms", r.ms_preprocess}, {"match_ms", r.ms_match}, {"corr_ms", r.ms_correspond},
                {"relink_ms", r.ms_relink}, {"keys_ms", r.ms_keys}, {"total_ms", r.ms_total}};
        });
    const std::size_t pairs = last.report.matching.pairs.size();
    auto& c = state.counters;
    c["V_src"] = source.vertex_count(), c["V_tgt"] = target.vertex_count();
    c["P_src"] = source.part_count(), c["P_tgt"] = target.part_count();
    c["pairs"] = static_cast<double>(pairs);
    if (paper) paper_counters(state, kPaperTotalMs);
}

template <class Inputs>
void guarded(benchmark::State& state, Inputs inputs, bool paper) {
    shapeblend::bench::guarded(
        state, inputs,
        [](const std::pair<const Shape*, const Shape*>& pair) {
            shapeblend::VertexBlendOptions options;
            options.weights = kWeights;
            benchmark::DoNotOptimize(shapeblend::morph_vertex_blend(*pair.first, *pair.second, options).sequence.keys.data());
        },
        [paper](benchmark::State& s, const std::pair<const Shape*, const Shape*>& pair) {
            run_morph(s, *pair.first, *pair.second, paper);
        });
}

bool register_all() {
    // (a) the paper-sized pair, in the paper's direction (7 parts -> 11 parts) and reversed.
    configure(benchmark::RegisterBenchmark("PaperPair/light_plane_to_airliner/paper:970ms", [](benchmark::State& s) {
        guarded(s, [] { return std::pair(&sample("light_plane", 0), &sample("airliner", 0)); }, true);
    }));
    configure(benchmark::RegisterBenchmark("PaperPair/airliner_to_light_plane/paper:970ms", [](benchmark::State& s) {
        guarded(s, [] { return std::pair(&sample("airliner", 0), &sample("light_plane", 0)); }, true);
    }));

    // (b) real models.
    const fs::path planes = data_dir() / "planes";
    if (!fs::is_directory(planes)) {
        std::fprintf(stderr,
                     "note: %s is absent, the Planes/ cases are skipped (set SHAPEBLEND_DATA to the folder that "
                     "holds planes/)\n",
                     planes.string().c_str());
        const std::string message = "no data folder " + planes.string() + " (set SHAPEBLEND_DATA)";
        configure(benchmark::RegisterBenchmark("Planes/skipped_no_data", [message](benchmark::State& s) {
            s.SkipWithError(message.c_str());
        }));
    } else {
        std::vector<std::pair<std::string, std::string>> pairs = {
            {"c182", "fokker50"}, {"fokker50", "c182"},  // single prop <-> twin turboprop airliner
            {"bravo", "a6m2"},    {"a6m2", "bravo"},     // business jet <-> WW2 fighter (the largest pair)
            {"T38", "ercoupe"},   {"ercoupe", "T38"},    // jet trainer <-> light twin-tail prop
            {"c182", "a6m2"},                            // two single-prop planes
            {"bravo", "fokker50"},                       // two twins, most parts
        };
        if (env_or("SHAPEBLEND_BENCH_ALL_PAIRS", "0") != "0") {
            pairs.clear();
            std::vector<std::string> names;
            for (const auto& entry : fs::directory_iterator(planes))
                if (entry.path().extension() == ".obj") names.push_back(entry.path().stem().string());
            std::sort(names.begin(), names.end());
            for (const auto& a : names)
                for (const auto& b : names)
                    if (a != b) pairs.emplace_back(a, b);
        }
        for (const auto& [a, b] : pairs)
            configure(benchmark::RegisterBenchmark(("Planes/" + a + "_to_" + b).c_str(), [a, b](benchmark::State& s) {
                guarded(s, [&] { return std::pair(&plane(a), &plane(b)); }, false);
            }));
    }

    // (c) scaling: the sample pair at ×4, ×16 and ×64 the vertices.
    for (const int levels : {1, 2, 3})
        configure(benchmark::RegisterBenchmark(("Scaling/light_plane_to_airliner/subdiv:" + std::to_string(levels)).c_str(),
                                               [levels](benchmark::State& s) {
                                                   guarded(s, [levels] {
                                                       return std::pair(&sample("light_plane", levels),
                                                                        &sample("airliner", levels));
                                                   }, false);
                                               }));
    return true;
}

[[maybe_unused]] const bool registered = register_all();

}  // namespace
