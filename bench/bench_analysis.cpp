/// Engine benchmark of the shape analysis of Jain et al. 2012 §3.1 (analyze: segmentation, blue-noise
/// sampling, eigen-transformations, contacts, symmetry, hierarchy), against the paper's figure: a
/// 2.5 M-polygon robot analysed in about 10 s. Our aim: ≤ 2 s for 2.5 M triangles with hundreds
/// of parts on this 2-core machine, everything but the automatic single-piece segmentation, which
/// is timed separately (Segmentation/...).
///
/// Cases (inputs built before the timed loop; one untimed warm-up call each):
///   Fleet/airliners:M/subdiv:L   M copies of samples.airliner() (11 parts each) on a grid, every
///                                polygon split into quads L times (×4 triangles per level):
///                                from ≈ 12 k triangles / 11 parts to ≈ 2.5 M triangles / 572 parts;
///   Segmentation/<organic>       sdf_segmentation of the closed models of $SHAPEBLEND_DATA/organic.
/// Counters: triangles, parts, samples, contacts, levels; the analysis's own stage times (ms);
/// peak_rss_MB, the process's peak resident memory after the case (Fleet cases run smallest first).
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <string>
#include <vector>

#include "analysis/shape_analysis.h"
#include "inputs.h"

namespace {

using namespace shapeblend::bench;

double peak_rss_mb() {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    return static_cast<double>(usage.ru_maxrss) / 1024.0;  // Linux: kilobytes
}

void run_analysis(benchmark::State& state, int copies, int levels) {
    const Shape& shape = fleet("airliner", copies, levels);
    shapeblend::ShapeAnalysis analysis = shapeblend::analyze(shape);  // warm-up, and the counters' source
    for (auto _ : state) {
        analysis = shapeblend::analyze(shape);
        benchmark::DoNotOptimize(analysis);
    }
    std::size_t samples = 0;
    for (const auto& s : analysis.samples) samples += static_cast<std::size_t>(s.points.rows());
    state.counters["triangles"] = static_cast<double>(shapeblend::triangulate(shape).face.size());
    state.counters["parts"] = analysis.part_count();
    state.counters["samples"] = static_cast<double>(samples);
    state.counters["contacts"] = static_cast<double>(analysis.contacts.size());
    state.counters["levels"] = static_cast<double>(analysis.hierarchy.levels.size());
    state.counters["symmetry"] = static_cast<double>(analysis.symmetry.kind);  // 1 reflection, 2 translation, 3 rotation
    state.counters["sampling_ms"] = analysis.ms_sampling;
    state.counters["contacts_ms"] = analysis.ms_contacts;
    state.counters["symmetry_ms"] = analysis.ms_symmetry;
    state.counters["hierarchy_ms"] = analysis.ms_hierarchy;
    state.counters["total_ms"] = analysis.ms_total;
    state.counters["paper_s"] = 10.0;  // 2.5 M polygons
    state.counters["peak_rss_MB"] = peak_rss_mb();
}

void run_segmentation(benchmark::State& state, const fs::path& path) {
    const Shape shape = read_shape_file(path);
    std::vector<std::int64_t> labels;
    for (auto _ : state) labels = shapeblend::sdf_segmentation(shape);
    std::int64_t segments = 0;
    for (const auto label : labels) segments = std::max(segments, label + 1);
    state.counters["faces"] = shape.face_count();
    state.counters["segments"] = static_cast<double>(segments);
}

const bool registered = [] {
    struct Case {
        int copies, levels;
    };
    // ≈ 12 k, 95 k, 380 k, 1.4 M and 2.5 M triangles
    for (const Case c : {Case{1, 0}, Case{8, 0}, Case{8, 1}, Case{30, 1}, Case{52, 1}})
        benchmark::RegisterBenchmark(
            ("Fleet/airliners:" + std::to_string(c.copies) + "/subdiv:" + std::to_string(c.levels)).c_str(),
            [c](benchmark::State& state) { run_analysis(state, c.copies, c.levels); })
            ->Unit(benchmark::kMillisecond)
            ->UseRealTime()
            ->MeasureProcessCPUTime();
    const fs::path organic = data_dir() / "organic";
    for (const char* name : {"hand", "cow", "camel", "man"}) {
        const fs::path path = organic / (std::string(name) + ".off");
        if (!fs::exists(path)) continue;
        benchmark::RegisterBenchmark(("Segmentation/" + std::string(name)).c_str(),
                                     [path](benchmark::State& state) { run_segmentation(state, path); })
            ->Unit(benchmark::kMillisecond)
            ->UseRealTime()
            ->Iterations(1)
            ->Repetitions(1);
    }
    return true;
}();

}  // namespace
