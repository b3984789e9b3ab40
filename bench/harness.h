#pragma once
/// What the engine benchmarks share: the case settings, and a guard that builds a case's inputs
/// outside the timing, warms up once and turns a missing input or an engine error into a skipped
/// case with the reason instead of a failed run.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <exception>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "inputs.h"

namespace shapeblend::bench {

/// Wall-clock time is what a user waits for; CPU time is the whole process's (the engine may use threads).
inline void configure(benchmark::internal::Benchmark* b) {
    b->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime();
}

/// A model of $SHAPEBLEND_DATA/organic (NAME.off).
inline const Shape& organic(const std::string& name) {
    const fs::path path = data_dir() / "organic" / (name + ".off");
    return cached(path.string(), [&] { return read_shape_file(path); });
}

/// Whether $SHAPEBLEND_DATA/organic exists; when it does not, says so and registers one skipped
/// case "Organic/skipped_no_data" in place of the Organic/ cases.
inline bool organic_data_or_skip() {
    const fs::path dir = data_dir() / "organic";
    if (fs::is_directory(dir)) return true;
    std::fprintf(stderr, "note: %s is absent, the Organic/ cases are skipped (set SHAPEBLEND_DATA)\n", dir.string().c_str());
    const std::string message = "no data folder " + dir.string() + " (set SHAPEBLEND_DATA)";
    configure(benchmark::RegisterBenchmark("Organic/skipped_no_data", [message](benchmark::State& s) {
        s.SkipWithError(message.c_str());
    }));
    return false;
}

/// inputs() → the case's inputs (any ordered value: shape pointers); warm_up(inputs) runs one untimed
/// call the first time these inputs are seen (page faults of the first allocations and cold caches would
/// otherwise land in the first repetition: Google Benchmark 1.7 has no warm-up); run(state, inputs) measures.
template <class Inputs, class WarmUp, class Run>
void guarded(benchmark::State& state, Inputs inputs, WarmUp warm_up, Run run) {
    decltype(inputs()) built;
    try {
        built = inputs();
    } catch (const std::exception& error) {
        state.SkipWithError(error.what());
        return;
    }
    try {
        static std::set<decltype(inputs())> warmed;
        if (warmed.insert(built).second) warm_up(built);
        run(state, built);
    } catch (const std::exception& error) {
        state.SkipWithError((std::string("the engine threw: ") + error.what()).c_str());
    }
}

/// The timed loop: call() once per iteration (a morph result with .sequence and .report), each
/// stages(report) entry (counter name, ms) averaged over the iterations into state.counters.
/// Returns the last result (for the size counters).
template <class Call, class Stages>
auto measure(benchmark::State& state, Call call, Stages stages) {
    decltype(call()) last;
    std::map<std::string, double> sums;
    for (auto _ : state) {
        auto result = call();
        benchmark::DoNotOptimize(result.sequence.keys.data());
        for (const auto& [name, ms] : stages(result.report)) sums[name] += ms;
        last = std::move(result);
        benchmark::ClobberMemory();
    }
    const double n = static_cast<double>(std::max<benchmark::IterationCount>(1, state.iterations()));
    for (const auto& [name, sum] : sums) state.counters[name] = sum / n;
    return last;
}

/// Per-call counters paper_ms and x_paper (how many times faster than the paper's figure).
inline void paper_counters(benchmark::State& state, double paper_ms) {
    state.counters["paper_ms"] = paper_ms;
    const double total = state.counters["total_ms"];
    state.counters["x_paper"] = total > 0 ? paper_ms / total : 0.0;
}

}  // namespace shapeblend::bench
