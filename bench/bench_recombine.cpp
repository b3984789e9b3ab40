/// Engine benchmark of the part-recombination morph of Jain et al. 2012 §3.2 with the analysis
/// cached, against the paper's figures for two ≈ 2.5 M-polygon robots: shape matching 720 ms, the
/// rest of the synthesis at 5 fps. Our aims: matching ≤ 50 ms, one in-between ≤ 20 ms (node
/// selection + mass-spring ≤ 1 ms, every output vertex written at memory speed).
///
/// Inputs (built and analysed once, outside the timed loops; analysis with the default options):
///   source  52 copies of samples.airliner() (11 parts each) on a grid, every polygon split into
///           quads once: ≈ 1.24 M quads = 2.5 M triangles, 572 parts;
///   target  64 copies of samples.light_plane() (7 parts each), likewise: ≈ 1.25 M quads, 448 parts.
/// Cases:
///   Plan/...        plan_recombination with the placement of a first plan reused (what re-planning with
///                   other settings costs); counters: its stages (match = Algorithm 1, contacts = node
///                   contacts + schedule, layout = the output vertex layout), slots, levels;
///   PlanWithAlignment/...  the same with align_pair (PCA candidates) included;
///   Solve/w:0.5     node selection + contact enforcement (solve_layout) at w = 0.5;
///   Evaluate/w:0.5  one in-between, everything included (solve_layout + writing all N vertices);
///   Sequence/keys:6 the six keys of the default weights (recombination_sequence, faces included).
/// Run: ./dev.sh bench (bench/run.sh builds it in Release and runs it; about 10 s of it, most of
/// that the two analyses).
#include <benchmark/benchmark.h>

#include <memory>
#include <string>
#include <vector>

#include "analysis/shape_analysis.h"
#include "inputs.h"
#include "recombine/recombine.h"

namespace {

using namespace shapeblend::bench;

struct Pair {
    const Shape* source;
    const Shape* target;
    shapeblend::ShapeAnalysis source_analysis, target_analysis;
    shapeblend::RecombinePlan plan;  ///< with the default options (the placement reused by Plan/...)
};

const Pair& pair() {
    static const std::unique_ptr<Pair> p = [] {
        auto q = std::make_unique<Pair>();
        q->source = &fleet("airliner", 52, 1);
        q->target = &fleet("light_plane", 64, 1);
        q->source_analysis = shapeblend::analyze(*q->source);
        q->target_analysis = shapeblend::analyze(*q->target);
        q->plan = shapeblend::plan_recombination(*q->source, q->source_analysis, *q->target, q->target_analysis);
        return q;
    }();
    return *p;
}

void add_inputs(benchmark::State& state, const Pair& p) {
    state.counters["triangles_source"] = static_cast<double>(shapeblend::triangulate(*p.source).face.size());
    state.counters["triangles_target"] = static_cast<double>(shapeblend::triangulate(*p.target).face.size());
    state.counters["parts"] = p.source_analysis.part_count() + p.target_analysis.part_count();
    state.counters["vertices_out"] = p.plan.vertex_count();
    state.counters["slots"] = p.plan.slot_count();
}

void run_plan(benchmark::State& state, bool with_alignment) {
    const Pair& p = pair();
    shapeblend::RecombineOptions options;
    if (!with_alignment) options.placement = p.plan.alignment;
    shapeblend::RecombinePlan plan;
    for (auto _ : state) {
        plan = shapeblend::plan_recombination(*p.source, p.source_analysis, *p.target, p.target_analysis, options);
        benchmark::DoNotOptimize(plan);
    }
    add_inputs(state, p);
    state.counters["levels"] = static_cast<double>(plan.match.source.size());
    state.counters["analysis_finest"] = static_cast<double>(p.source_analysis.hierarchy.levels.back().size());
    state.counters["source_merges"] = plan.match.source_merges;
    state.counters["regrouped"] = plan.match.target_regrouped;
    state.counters["align_ms"] = plan.ms_align;
    state.counters["match_ms"] = plan.ms_match;
    state.counters["contacts_ms"] = plan.ms_contacts;
    state.counters["layout_ms"] = plan.ms_layout;
    state.counters["paper_match_ms"] = 720.0;
}

void run_solve(benchmark::State& state, double w) {
    const Pair& p = pair();
    shapeblend::ContactSolution solution;
    for (auto _ : state) {
        solution = shapeblend::solve_layout(p.plan, w);
        benchmark::DoNotOptimize(solution);
    }
    add_inputs(state, p);
    state.counters["springs"] = static_cast<double>(solution.springs.size());
    state.counters["conflicting"] = static_cast<double>(solution.conflicting.size());
    state.counters["iterations"] = solution.iterations;
}

void run_evaluate(benchmark::State& state, double w) {
    const Pair& p = pair();
    std::vector<float> out(3 * static_cast<std::size_t>(p.plan.vertex_count()));
    shapeblend::evaluate(p.plan, w, out.data());  // pages touched once
    for (auto _ : state) {
        shapeblend::evaluate(p.plan, w, out.data());
        benchmark::ClobberMemory();
    }
    add_inputs(state, p);
    state.counters["MB_written"] = static_cast<double>(out.size() * sizeof(float)) / 1e6;
    state.counters["paper_ms"] = 200.0;  // 5 fps
}

void run_sequence(benchmark::State& state) {
    const Pair& p = pair();
    const std::vector<double> weights = {0.0, 0.2, 0.4, 0.6, 0.8, 1.0};
    shapeblend::MorphSequence sequence;
    for (auto _ : state) {
        sequence = shapeblend::recombination_sequence(p.plan, *p.source, *p.target, weights);
        benchmark::DoNotOptimize(sequence);
    }
    add_inputs(state, p);
    state.counters["keys_MB"] = static_cast<double>(sequence.keys.size() * sizeof(float)) / 1e6;
}

const bool registered = [] {
    const auto setup = [](benchmark::internal::Benchmark* b) {
        return b->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime();
    };
    setup(benchmark::RegisterBenchmark("Plan/airliners:52-light_planes:64", [](benchmark::State& s) { run_plan(s, false); }));
    setup(benchmark::RegisterBenchmark("PlanWithAlignment/airliners:52-light_planes:64",
                                       [](benchmark::State& s) { run_plan(s, true); }));
    setup(benchmark::RegisterBenchmark("Solve/w:0.5", [](benchmark::State& s) { run_solve(s, 0.5); }));
    setup(benchmark::RegisterBenchmark("Evaluate/w:0.5", [](benchmark::State& s) { run_evaluate(s, 0.5); }));
    setup(benchmark::RegisterBenchmark("Evaluate/w:0.0", [](benchmark::State& s) { run_evaluate(s, 0.0); }));
    setup(benchmark::RegisterBenchmark("Sequence/keys:6", [](benchmark::State& s) { run_sequence(s); }));
    return true;
}();

}  // namespace
