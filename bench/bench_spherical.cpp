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
#include <exception>
#include <filesystem>
#include <set>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "inputs.h"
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
    double prep = 0, match = 0, param = 0, overlay = 0, relink = 0, keys = 0, total = 0;
    shapeblend::SphericalBlendResult last;
    for (auto _ : state) {
        shapeblend::SphericalBlendResult result = shapeblend::morph_spherical(source, target, options);
        benchmark::DoNotOptimize(result.sequence.keys.data());
        const shapeblend::SphericalBlendReport& r = result.report;
        prep += r.ms_preprocess, match += r.ms_match, param += r.ms_parameterize, overlay += r.ms_overlay;
        relink += r.ms_relink, keys += r.ms_keys, total += r.ms_total;
        last = std::move(result);
        benchmark::ClobberMemory();
    }
    const double n = static_cast<double>(std::max<benchmark::IterationCount>(1, state.iterations()));
    auto& c = state.counters;
    c["prep_ms"] = prep / n, c["match_ms"] = match / n, c["param_ms"] = param / n, c["overlay_ms"] = overlay / n;
    c["relink_ms"] = relink / n, c["keys_ms"] = keys / n, c["total_ms"] = total / n;
    c["V_src"] = source.vertex_count(), c["V_tgt"] = target.vertex_count();
    c["V_c"] = last.sequence.vertex_count;
    double crossings = 0, inverted = 0, fallbacks = 0;
    for (const auto& p : last.report.pairs) {
        crossings += p.crossings, fallbacks += p.vertex_blend;
        inverted += p.source_inverted + p.target_inverted + p.combined_inverted;
    }
    c["crossings"] = crossings, c["inverted"] = inverted, c["fallbacks"] = fallbacks;
    c["pairs"] = static_cast<double>(last.report.pairs.size());
    if (paper) {
        c["paper_ms"] = kPaperTotalMs;
        c["x_paper"] = total > 0 ? kPaperTotalMs / (total / n) : 0.0;
    }
}

template <class Inputs>
void guarded(benchmark::State& state, Inputs inputs, bool paper) {
    const Shape *source = nullptr, *target = nullptr;
    try {
        std::tie(source, target) = inputs();
    } catch (const std::exception& error) {
        state.SkipWithError(error.what());
        return;
    }
    try {
        static std::set<std::pair<const Shape*, const Shape*>> warmed;
        if (warmed.emplace(source, target).second)
            benchmark::DoNotOptimize(shapeblend::morph_spherical(*source, *target, options_of()).sequence.keys.data());
        run_morph(state, *source, *target, paper);
    } catch (const std::exception& error) {
        state.SkipWithError((std::string("the engine threw: ") + error.what()).c_str());
    }
}

void configure(benchmark::internal::Benchmark* b) {
    b->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime();
}

const Shape& organic(const std::string& name) {
    const fs::path path = data_dir() / "organic" / (name + ".off");
    return cached(path.string(), [&] { return read_shape_file(path); });
}

bool register_all() {
    configure(benchmark::RegisterBenchmark("PaperPair/light_plane_to_airliner/paper:170s", [](benchmark::State& s) {
        guarded(s, [] { return std::pair(&sample("light_plane", 0), &sample("airliner", 0)); }, true);
    }));
    configure(benchmark::RegisterBenchmark("PaperPair/airliner_to_light_plane/paper:170s", [](benchmark::State& s) {
        guarded(s, [] { return std::pair(&sample("airliner", 0), &sample("light_plane", 0)); }, true);
    }));

    const fs::path organic_dir = data_dir() / "organic";
    if (!fs::is_directory(organic_dir)) {
        std::fprintf(stderr, "note: %s is absent, the Organic/ cases are skipped (set SHAPEBLEND_DATA)\n",
                     organic_dir.string().c_str());
        const std::string message = "no data folder " + organic_dir.string() + " (set SHAPEBLEND_DATA)";
        configure(benchmark::RegisterBenchmark("Organic/skipped_no_data", [message](benchmark::State& s) {
            s.SkipWithError(message.c_str());
        }));
    } else {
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
