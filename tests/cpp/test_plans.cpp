// The plans behind the live preview: planned once, evaluated at any weight. A recombination chain's
// sequence is its plan evaluated at the weights (chain_sequence), and a smooth blend's keys are the
// plan's slices (SmoothPlan::slice), so a slice between two keys is what a finer sequence would hold.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "analysis/shape_analysis.h"
#include "core/errors.h"
#include "recombine/recombine.h"
#include "smooth/smooth_blend.h"
#include "generators.h"

namespace shapeblend {
namespace {

using namespace test;

std::vector<float> key_of(const MorphSequence& s, std::size_t k) {
    const std::size_t N3 = 3 * static_cast<std::size_t>(s.vertex_count);
    return {s.keys.begin() + static_cast<std::ptrdiff_t>(k * N3), s.keys.begin() + static_cast<std::ptrdiff_t>((k + 1) * N3)};
}

TEST(Plans, ARecombinationPlanEvaluatesItsKeysAndAnyWeightInBetween) {
    const Shape four = make_table("four", 0.9, 4), three = make_table("three", 1.2, 3);
    AnalysisOptions coarse;
    coarse.sampling.relative_spacing = 0.03;
    const ShapeAnalysis a = analyze(four, coarse), b = analyze(three, coarse);
    RecombineOptions options;
    options.weights = {0.0, 0.5, 1.0};
    const ChainPlan chain = single_blend(plan_recombination(four, a, three, b, options));
    const MorphSequence coarse_keys = chain_sequence(chain, {&four, &three}, options.weights);
    const MorphSequence fine = chain_sequence(chain, {&four, &three}, {0.0, 0.1, 0.3, 0.5, 0.7, 1.0});
    std::vector<float> out(3 * static_cast<std::size_t>(chain.vertex_count()));
    for (std::size_t k = 0; k < options.weights.size(); ++k) {
        evaluate_chain(chain, options.weights[k], out.data());
        EXPECT_EQ(out, key_of(coarse_keys, k));
    }
    evaluate_chain(chain, 0.3, out.data());
    EXPECT_EQ(out, key_of(fine, 2));
    // the plan's in-between at 0.3 is not the halfway mix of the keys at 0 and 0.5 (parts swap, not fade)
    const std::vector<float> k0 = key_of(coarse_keys, 0), k1 = key_of(coarse_keys, 1);
    double largest = 0.0;
    for (std::size_t i = 0; i < out.size(); ++i) largest = std::max(largest, static_cast<double>(std::abs(out[i] - (0.4f * k0[i] + 0.6f * k1[i]))));
    EXPECT_GT(largest, 0.05);
    EXPECT_THROW(chain_sequence(chain, {&four}, options.weights), InvalidInput);
}

TEST(Plans, ASmoothPlanSlicesItsKeysExactlyAndMatchesAFinerSequence) {
    const Shape a = make_ellipsoid(3, {1, 1, 1}, "sphere");
    const Shape b = make_ellipsoid(3, {1.5, 0.8, 0.7}, "long");
    const Shape c = make_ellipsoid(3, {0.7, 1.3, 0.9}, "wide");
    SmoothBlendOptions options;
    options.weights = {0.0, 0.5, 1.0};
    const SmoothBlendResult coarse = morph_smooth({&a, &b, &c}, options);
    options.weights = {0.0, 0.2, 0.5, 0.9, 1.0};
    const SmoothBlendResult fine = morph_smooth({&a, &b, &c}, options);
    const SmoothPlan& plan = coarse.plan;
    ASSERT_EQ(plan.vertex_count, coarse.sequence.vertex_count);
    std::vector<float> out(3 * static_cast<std::size_t>(plan.vertex_count)), progress(static_cast<std::size_t>(plan.vertex_count));
    for (std::size_t k = 0; k < 3; ++k) {
        plan.slice(coarse.sequence.weights[k], out.data(), progress.data());
        EXPECT_EQ(out, key_of(coarse.sequence, k));
        EXPECT_EQ(progress, coarse.progress[k]);
    }
    for (std::size_t k = 0; k < fine.sequence.weights.size(); ++k) {
        plan.slice(fine.sequence.weights[k], out.data());
        EXPECT_EQ(out, key_of(fine.sequence, k));
    }
    EXPECT_THROW(plan.slice(1.5, out.data()), InvalidInput);
}

}  // namespace
}  // namespace shapeblend
