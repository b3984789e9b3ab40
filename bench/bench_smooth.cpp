/// Engine benchmark of seed 002's smooth interpolator (morph_smooth), against the paper's figure
/// (§3 and §4): "computing a blended shape ... took about 5 min" for a blend of about 25 000
/// triangles (mannequin head → tiger head at level 4, 5632 triangles a key; Pentium III 700 MHz),
/// "including reparameterization, initial meshing, variational optimization, and shape extraction".
///
/// The measured unit is one whole call with K = 6 slices (t = 0, 0.2, ..., 1), the default 41
/// layers and detail transfer, inputs read before the timed loop, one untimed warm-up call per case.
/// Counters (per call, averaged): the engine's own report (SmoothBlendReport::ms_*): prep_ms,
/// param_ms (every key's spherical parameterization), overlay_ms (the shared surface), detail_ms,
/// solve_ms (the I-mesh and the details along t), keys_ms (slices, topology, corner maps), total_ms;
/// V_keys — input vertices of all keys; V_out, T_out — the shared surface; cg_iter — conjugate-
/// gradient iterations of the I-mesh; paper_ms = 300 000 and x_paper = paper_ms / total_ms.
///
/// Cases:
///   Organic/A_to_B[_to_C]   $SHAPEBLEND_DATA/organic, skipped with a note when absent;
///   Scaling/blob_to_box/V:N samples.blob() into a subdivided box, about N vertices each
///                           (write_samples.py), the shared surface growing to about 200 k triangles;
///   Source/...              the two-key cases with topology = Source (issue 13 item 2: the source's mesh carried
///                           by the cross-parameterization; correspond_ms and refine_ms in the counters, the
///                           shared surface the source's vertices and the appended ones).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "harness.h"
#include "smooth/smooth_blend.h"

namespace {

using namespace shapeblend::bench;

constexpr double kPaperTotalMs = 300000.0;  // seed 002 §3: about 5 minutes for a 25 k-triangle blend

shapeblend::SmoothBlendOptions options_of(bool source = false) {
    shapeblend::SmoothBlendOptions options;
    options.weights = {0.0, 0.2, 0.4, 0.6, 0.8, 1.0};
    if (source) options.topology = shapeblend::OutputTopology::Source;
    return options;
}

void run_morph(benchmark::State& state, const std::vector<const Shape*>& keys, bool source) {
    const shapeblend::SmoothBlendOptions options = options_of(source);
    const shapeblend::SmoothBlendResult last = measure(
        state, [&] { return shapeblend::morph_smooth(keys, options); },
        [](const shapeblend::SmoothBlendReport& r) {
            return std::vector<std::pair<const char*, double>>{
                {"prep_ms", r.ms_preprocess}, {"param_ms", r.ms_parameterize}, {"overlay_ms", r.ms_overlay},
                {"detail_ms", r.ms_detail}, {"solve_ms", r.ms_solve}, {"keys_ms", r.ms_keys}, {"total_ms", r.ms_total},
                {"correspond_ms", r.ms_correspond}, {"refine_ms", r.ms_refine}};
        });
    auto& c = state.counters;
    double vertices = 0;
    for (const Shape* k : keys) vertices += k->vertex_count();
    c["V_keys"] = vertices;
    c["V_out"] = last.report.shared_vertices, c["T_out"] = last.report.shared_triangles;
    c["cg_iter"] = last.report.interpolation.iterations;
    c["inverted"] = last.report.shared_inverted;
    if (source) c["hausdorff_pct"] = 100.0 * last.report.hausdorff;
    paper_counters(state, kPaperTotalMs);
}

template <class Inputs>
void guarded(benchmark::State& state, Inputs inputs, bool source = false) {
    shapeblend::bench::guarded(
        state, inputs,
        [source](const std::vector<const Shape*>& keys) {
            benchmark::DoNotOptimize(shapeblend::morph_smooth(keys, options_of(source)).sequence.keys.data());
        },
        [source](benchmark::State& s, const std::vector<const Shape*>& keys) { run_morph(s, keys, source); });
}

bool register_all() {
    if (organic_data_or_skip()) {
        const std::vector<std::vector<std::string>> chains = {
            {"hand", "spool"}, {"spool", "cow"}, {"hand", "cow"}, {"hand", "spool", "cow"}};
        for (const bool source : {false, true})
            for (const auto& chain : chains) {
                if (source && chain.size() > 2) continue;  // (the source topology takes two keys)
                std::string name = source ? "Source/Organic/" : "Organic/";
                name += chain[0];
                for (std::size_t i = 1; i < chain.size(); ++i) name += "_to_" + chain[i];
                configure(benchmark::RegisterBenchmark(name.c_str(), [chain, source](benchmark::State& s) {
                    guarded(s, [&] {
                        std::vector<const Shape*> keys;
                        for (const std::string& k : chain) keys.push_back(&organic(k));
                        return keys;
                    }, source);
                }));
            }
    }
    for (const bool source : {false, true})
        for (const int n : {1000, 4000, 16000})
            configure(benchmark::RegisterBenchmark(
                (std::string(source ? "Source/Scaling/blob_to_box/V:" : "Scaling/blob_to_box/V:") += std::to_string(n)).c_str(),
                [n, source](benchmark::State& s) {
                    guarded(s, [n] {
                        std::string blob = "blob_", box = "box_";  // (not "_" + to_string: GCC 12's -Wrestrict false positive)
                        blob += std::to_string(n), box += std::to_string(n);
                        return std::vector<const Shape*>{&sample(blob, 0), &sample(box, 0)};
                    }, source);
                }));
    return true;
}

[[maybe_unused]] const bool registered = register_all();

}  // namespace
