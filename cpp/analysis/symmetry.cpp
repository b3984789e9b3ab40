#include "analysis/symmetry.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <string>
#include <tuple>
#include <utility>

#include "core/errors.h"
#include "core/random.h"
#include "core/spatial.h"

namespace shapeblend {

// ---- Symmetry::apply / inverse ------------------------------------------------------------
namespace {

/// Rodrigues' formula: p rotated by `angle` (right-handed) about the line centre + t·axis.
Vector3 rotate(const Vector3& p, const Vector3& axis, const Vector3& centre, double angle) {
    const Vector3 v = p - centre;
    const double c = std::cos(angle), s = std::sin(angle);
    return centre + v * c + axis.cross(v) * s + axis * (axis.dot(v) * (1.0 - c));
}

}  // namespace

Vector3 Symmetry::apply(const Vector3& p) const {
    switch (kind) {
        case SymmetryKind::Reflection: return p - 2.0 * normal.dot(p - point) * normal;
        case SymmetryKind::Translation: return p + offset;
        case SymmetryKind::Rotation: return rotate(p, axis, centre, angle);
        case SymmetryKind::None: break;
    }
    return p;
}

Vector3 Symmetry::inverse(const Vector3& p) const {
    switch (kind) {
        case SymmetryKind::Reflection: return apply(p);  // an involution
        case SymmetryKind::Translation: return p - offset;
        case SymmetryKind::Rotation: return rotate(p, axis, centre, -angle);
        case SymmetryKind::None: break;
    }
    return p;
}

namespace {

/// Probe points per part for the shape check (evenly strided over its samples): enough for the mean
/// nearest distance to tell a copy (about half the sample spacing) from a clearly chiral part's mirror
/// image, few enough to keep a candidate's cost at #parts × 32 kd-tree queries at most.
constexpr int kShapeProbes = 32;
/// Near-collinear centre triples (|a × b| below this fraction of the longest edge²) give no circle.
constexpr double kCollinear = 1e-3;
/// Ties in support between a generator and its multiple (a translation by 2d, a rotation by 2θ):
/// the one at most this fraction of the other's length / angle wins.
constexpr double kClearlySmaller = 0.75;

std::string part_name(int part) { return "part " + std::to_string(part); }

/// Everything the detectors share about one subset; built once (dominant_symmetry reuses it for
/// all three kinds). Positions i index `parts`; the kd-trees over samples are built on first use.
class Context {
public:
    Context(const SymmetryInput& input, const SymmetryOptions& options) : options_(options) {
        if (input.frames.size() != input.samples.size())
            throw InvalidInput("symmetry detection got " + std::to_string(input.frames.size()) + " frames but " +
                               std::to_string(input.samples.size()) + " sample sets; pass one of each per part");
        if (!std::isfinite(input.diagonal) || !(input.diagonal > 0.0))
            throw InvalidInput("symmetry detection needs a positive, finite bounding-box diagonal (got " +
                               std::to_string(input.diagonal) + ")");
        for (const double t : {options.position_tolerance, options.eigenvalue_tolerance, options.shape_tolerance,
                               options.min_support})
            if (!std::isfinite(t) || t < 0.0)
                throw InvalidInput("symmetry options: tolerances and min_support must be finite and ≥ 0 (got " +
                                   std::to_string(t) + ")");
        if (options.trials < 1)
            throw InvalidInput("symmetry options: trials must be ≥ 1 (got " + std::to_string(options.trials) + ")");

        const int count = static_cast<int>(input.frames.size());
        std::vector<char> seen(static_cast<std::size_t>(count), 0);
        for (const int part : input.parts) {
            if (part < 0 || part >= count)
                throw InvalidInput("symmetry subset names " + part_name(part) + " but the shape has " +
                                   std::to_string(count) + " parts");
            if (seen[static_cast<std::size_t>(part)]++)
                throw InvalidInput("symmetry subset names " + part_name(part) + " twice; list each part once");
        }

        parts_ = input.parts;
        diagonal_ = input.diagonal;
        position_tolerance_ = options.position_tolerance * input.diagonal;
        shape_tolerance_ = options.shape_tolerance * input.diagonal;
        const std::size_t n = parts_.size();
        centres_.resize(n);
        singular_.resize(n);
        samples_.resize(n);
        spacing_.resize(n);
        probes_.resize(n);
        indices_.resize(n);
        for (std::size_t i = 0; i < n; ++i) {
            const int part = parts_[i];
            const EigenTransform& frame = input.frames[static_cast<std::size_t>(part)];
            const RowMatrixX3d& points = input.samples[static_cast<std::size_t>(part)].points;
            if (!frame.centre.allFinite() || !frame.singular_values.allFinite() ||
                !(frame.singular_values.minCoeff() > 0.0))
                throw InvalidInput(part_name(part) + ": its eigen-transformation has a non-finite centre or a "
                                   "singular value ≤ 0; recompute it with eigen_transform of finite samples");
            if (!points.allFinite())
                throw InvalidInput(part_name(part) + ": its samples contain NaN or infinity; resample the part");
            centres_[i] = frame.centre;
            singular_[i] = frame.singular_values;
            samples_[i] = &points;
            spacing_[i] = input.samples[static_cast<std::size_t>(part)].spacing;
            const Eigen::Index rows = points.rows();
            if (rows == 0) continue;  // never matches (see the header)
            const Eigen::Index m = std::min<Eigen::Index>(rows, kShapeProbes);
            probes_[i].resize(m, 3);
            for (Eigen::Index r = 0; r < m; ++r) probes_[i].row(r) = points.row(r * rows / m);
            eligible_.push_back(static_cast<int>(i));
        }
        RowMatrixX3d eligible_centres(static_cast<Eigen::Index>(eligible_.size()), 3);
        for (std::size_t r = 0; r < eligible_.size(); ++r)
            eligible_centres.row(static_cast<Eigen::Index>(r)) = centre(eligible_[r]).transpose();
        centre_index_ = std::make_unique<PointIndex>(eligible_centres);
    }

    int size() const { return static_cast<int>(parts_.size()); }
    int part(int i) const { return parts_[static_cast<std::size_t>(i)]; }
    const Vector3& centre(int i) const { return centres_[static_cast<std::size_t>(i)]; }
    bool has_samples(int i) const { return probes_[static_cast<std::size_t>(i)].rows() > 0; }
    /// Positions of the parts that have samples (only they generate candidates and match).
    const std::vector<int>& eligible() const { return eligible_; }
    double position_tolerance() const { return position_tolerance_; }
    double diagonal() const { return diagonal_; }
    const SymmetryOptions& options() const { return options_; }

    /// "Similar eigenvalues" (paper): every singular value within the relative tolerance, or within
    /// the position tolerance in absolute terms (see SymmetryOptions::eigenvalue_tolerance).
    bool similar(int i, int j) const {
        const Vector3& a = singular_[static_cast<std::size_t>(i)];
        const Vector3& b = singular_[static_cast<std::size_t>(j)];
        for (int k = 0; k < 3; ++k) {
            const double allowed = std::max(options_.eigenvalue_tolerance * std::max(a(k), b(k)), position_tolerance_);
            if (std::abs(a(k) - b(k)) > allowed) return false;
        }
        return true;
    }

    /// The partner of part i at `image` (K c_i): the nearest part (ties: lowest position) whose centre
    /// lies within the position tolerance, that is similar to i and whose samples lie within the shape
    /// tolerance of i's probes mapped by `map`; i itself only if `self`. Returns {position, centre
    /// error} or {-1, ·}.
    template <class Map>
    std::pair<int, double> partner(int i, const Vector3& image, const Map& map, bool self) {
        if (!image.allFinite()) return {-1, 0.0};
        near_.clear();
        found_.clear();
        const double tol2 = position_tolerance_ * position_tolerance_;
        // (the query ball a little larger, so that the exact test below alone decides the border)
        centre_index_->within(image, position_tolerance_ * (1.0 + 1e-9), found_);
        for (const int r : found_) {
            const int j = eligible_[static_cast<std::size_t>(r)];
            const double d2 = (centre(j) - image).squaredNorm();
            if (d2 <= tol2) near_.emplace_back(d2, j);
        }
        std::sort(near_.begin(), near_.end());
        for (const auto& [d2, j] : near_)
            if ((self || j != i) && similar(i, j) && same_shape(i, j, map)) return {j, std::sqrt(d2)};
        return {-1, 0.0};
    }

private:
    /// Mean distance of i's probes mapped by `map` to j's samples ≤ the shape tolerance (stops as
    /// soon as the sum exceeds what the mean allows).
    template <class Map>
    bool same_shape(int i, int j, const Map& map) {
        const RowMatrixX3d& probes = probes_[static_cast<std::size_t>(i)];
        const PointIndex& target = index(j);
        // Two independent blue-noise samplings of one surface lie about half a spacing apart.
        const double budget = (shape_tolerance_ + 0.5 * spacing_[static_cast<std::size_t>(j)]) *
                              static_cast<double>(probes.rows());
        double sum = 0.0;
        for (Eigen::Index r = 0; r < probes.rows(); ++r) {
            sum += std::sqrt(target.nearest(map(Vector3(probes.row(r).transpose()))).squared_distance);
            if (sum > budget) return false;
        }
        return true;
    }

    const PointIndex& index(int j) {
        auto& slot = indices_[static_cast<std::size_t>(j)];
        if (!slot) slot = std::make_unique<PointIndex>(*samples_[static_cast<std::size_t>(j)]);
        return *slot;
    }

    SymmetryOptions options_;
    std::vector<int> parts_;
    double diagonal_ = 1.0, position_tolerance_ = 0.0, shape_tolerance_ = 0.0;
    std::vector<Vector3> centres_, singular_;
    std::vector<const RowMatrixX3d*> samples_;
    std::vector<double> spacing_;  ///< PartSamples::spacing of each
    std::vector<RowMatrixX3d> probes_;
    std::vector<std::unique_ptr<PointIndex>> indices_;
    std::vector<int> eligible_;
    std::unique_ptr<PointIndex> centre_index_;  ///< kd-tree over the centres of eligible_ (rows in that order)
    std::vector<int> found_;
    std::vector<std::pair<double, int>> near_;
};

/// x ↦ A x + b: K or K⁻¹ as one matrix product (no trigonometry per point).
struct Affine {
    Matrix3 A = Matrix3::Identity();
    Vector3 b = Vector3::Zero();
    Vector3 operator()(const Vector3& x) const { return A * x + b; }
    /// For the orthogonal A of every symmetry kind.
    Affine inverse() const { return {A.transpose(), -(A.transpose() * b)}; }
};

Affine affine(const Symmetry& K) {
    Affine f;
    switch (K.kind) {
        case SymmetryKind::Reflection:
            f.A -= 2.0 * K.normal * K.normal.transpose();
            f.b = 2.0 * K.normal.dot(K.point) * K.normal;
            break;
        case SymmetryKind::Translation: f.b = K.offset; break;
        case SymmetryKind::Rotation:
            f.A = Eigen::AngleAxisd(K.angle, K.axis).toRotationMatrix();
            f.b = K.centre - f.A * K.centre;
            break;
        case SymmetryKind::None: break;
    }
    return f;
}

/// A candidate K scored: count of supporting parts, mean centre error of the matches, partners.
struct Scored {
    Symmetry symmetry;
    int count = -1;  ///< -1: no candidate yet
    double residual = 0.0;
};

/// α(K): the parts mapped (by K, or for translations/rotations also by K⁻¹) onto a matching part.
/// A part may be its own partner when it lies on the reflection plane (K moves it by less than the
/// tolerance) or within the tolerance of the rotation axis, never under a translation: a rotation by
/// a small angle moves every part near its axis by less than the tolerance, and letting those
/// match themselves would give near-identity candidates a high support.
/// Stops early (count = -1) once the candidate can no longer reach `at_least`.
Scored evaluate(Context& ctx, const Symmetry& K, int at_least) {
    Scored s;
    s.symmetry = K;
    s.symmetry.partner.assign(static_cast<std::size_t>(ctx.size()), -1);
    const bool both_ways = K.kind != SymmetryKind::Reflection;
    const Affine forward = affine(K), backward = forward.inverse();
    int count = 0;
    double error = 0.0;
    const double tol = ctx.position_tolerance();
    for (int i = 0; i < ctx.size(); ++i) {
        if (ctx.has_samples(i)) {
            const Vector3& c = ctx.centre(i);
            const bool self = K.kind == SymmetryKind::Reflection ||
                              (K.kind == SymmetryKind::Rotation && (c - K.centre).cross(K.axis).norm() <= tol);
            auto [j, e] = ctx.partner(i, forward(c), forward, self);
            if (j >= 0) s.symmetry.partner[static_cast<std::size_t>(i)] = ctx.part(j);
            if (j < 0 && both_ways) std::tie(j, e) = ctx.partner(i, backward(c), backward, self);
            if (j >= 0) ++count, error += e;
        }
        if (count + (ctx.size() - 1 - i) < at_least) return Scored{};
    }
    s.count = count;
    s.residual = count > 0 ? error / count : 0.0;
    s.symmetry.support = ctx.size() > 0 ? static_cast<double>(count) / ctx.size() : 0.0;
    return s;
}

/// Whether candidate a beats the best so far b: more support; on a tie the generator rather than
/// its multiple (shorter offset, smaller angle), else the smaller mean centre error; else the first.
bool better(const Scored& a, const Scored& b) {
    if (a.count < 0) return false;
    if (b.count < 0 || a.count != b.count) return a.count > b.count;
    double la = 0.0, lb = 0.0;
    if (a.symmetry.kind == SymmetryKind::Translation) la = a.symmetry.offset.norm(), lb = b.symmetry.offset.norm();
    if (a.symmetry.kind == SymmetryKind::Rotation) la = a.symmetry.angle, lb = b.symmetry.angle;
    if (la > 0.0 && lb > 0.0) {
        if (la <= kClearlySmaller * lb) return true;
        if (lb <= kClearlySmaller * la) return false;
    }
    return a.residual < b.residual;
}

/// Flips v so that its largest-magnitude coordinate is positive (one representative of ±v).
Vector3 canonical_sign(const Vector3& v) {
    Eigen::Index k = 0;
    v.cwiseAbs().maxCoeff(&k);
    return v(k) < 0.0 ? Vector3(-v) : v;
}

/// Independent streams per kind from one user seed: the first splitmix64 output of seed ^ kind.
std::uint64_t stream_seed(std::uint64_t seed, unsigned kind) {
    std::uint64_t state = seed ^ kind;
    return splitmix64(state);
}

/// Candidate sources: pairs / triples of distinct, similar parts with samples ("two random parts",
/// restricted to parts that could map onto each other: a symmetry maps a part onto a similar one,
/// so this only removes hopeless candidates and raises RANSAC's hit rate on shapes with many
/// different parts). All of them when there are at most `trials`, else `trials` random draws.
class CandidateSource {
public:
    CandidateSource(const Context& ctx, std::uint64_t seed) : ctx_(ctx), rng_(seed) {
        const std::vector<int>& e = ctx.eligible();
        const std::size_t limit = static_cast<std::size_t>(ctx.options().trials);
        std::vector<char> has_match(static_cast<std::size_t>(ctx.size()), 0);
        for (std::size_t a = 0; a < e.size(); ++a)
            for (std::size_t b = a + 1; b < e.size(); ++b)
                if (ctx.similar(e[a], e[b])) {
                    has_match[static_cast<std::size_t>(e[a])] = has_match[static_cast<std::size_t>(e[b])] = 1;
                    if (pairs_.size() <= limit) pairs_.push_back({e[a], e[b]});
                    ++pair_count_;
                }
        for (const int i : e)
            if (has_match[static_cast<std::size_t>(i)]) matched_.push_back(i);
    }

    /// Calls f(j, k) for every candidate pair.
    template <class F>
    void pairs(F&& f) {
        const int trials = ctx_.options().trials;
        if (pair_count_ <= static_cast<std::size_t>(trials)) {
            for (const auto& [j, k] : pairs_) f(j, k);
            return;
        }
        for (int t = 0; t < trials; ++t) {
            const int j = matched_[static_cast<std::size_t>(uniform_index(rng_, matched_.size()))];
            const int k = pick(j, -1);
            if (k >= 0) f(j, k);
        }
    }

    /// Calls f(j, k, l) for every candidate triple (pairwise similar).
    template <class F>
    void triples(F&& f) {
        const int trials = ctx_.options().trials;
        if (pair_count_ <= static_cast<std::size_t>(trials)) {
            // Few similar pairs: enumerate the triples among them if they are few enough too.
            std::vector<std::array<int, 3>> all;
            for (std::size_t a = 0; a < pairs_.size() && all.size() <= static_cast<std::size_t>(trials); ++a)
                for (std::size_t b = a + 1; b < pairs_.size() && pairs_[b][0] == pairs_[a][0]; ++b) {
                    const int j = pairs_[a][0], k = pairs_[a][1], l = pairs_[b][1];
                    if (ctx_.similar(k, l)) all.push_back({j, k, l});
                }
            if (all.size() <= static_cast<std::size_t>(trials)) {
                for (const auto& [j, k, l] : all) f(j, k, l);
                return;
            }
        }
        for (int t = 0; t < trials; ++t) {
            const int j = matched_[static_cast<std::size_t>(uniform_index(rng_, matched_.size()))];
            const int k = pick(j, -1);
            const int l = k >= 0 ? pick(j, k) : -1;
            if (l >= 0) f(j, k, l);
        }
    }

private:
    /// A uniformly random part with samples, other than j and k, similar to j (and to k if k ≥ 0);
    /// -1 if none (reservoir sampling over one scan).
    int pick(int j, int k) {
        int chosen = -1, seen = 0;
        for (const int l : ctx_.eligible()) {
            if (l == j || l == k || !ctx_.similar(j, l) || (k >= 0 && !ctx_.similar(k, l))) continue;
            if (uniform_index(rng_, static_cast<std::size_t>(++seen)) == 0) chosen = l;
        }
        return chosen;
    }

    const Context& ctx_;
    std::mt19937_64 rng_;
    std::vector<std::array<int, 2>> pairs_;  ///< the first trials+1 similar pairs, (a, b) with a < b
    std::size_t pair_count_ = 0;
    std::vector<int> matched_;  ///< positions with at least one similar partner, ascending
};

Symmetry none_for(const Context& ctx) {
    Symmetry s;
    s.partner.assign(static_cast<std::size_t>(ctx.size()), -1);
    return s;
}

/// Runs the candidates through evaluate and keeps the best (without re-evaluating exact repeats,
/// which a regular structure produces many of).
class Best {
public:
    explicit Best(Context& ctx) : ctx_(ctx) {}
    void consider(const Symmetry& K, const std::array<double, 7>& key) {
        for (const auto& seen : seen_)
            if (same(seen, key)) return;
        seen_.push_back(key);
        Scored s = evaluate(ctx_, K, best_.count < 0 ? 0 : best_.count);
        if (better(s, best_)) best_ = std::move(s);
    }
    Symmetry result() const { return best_.count < 0 ? none_for(ctx_) : best_.symmetry; }

private:
    /// Keys are unitless (directions, angles, lengths over the diagonal): equal within 1e-9.
    static bool same(const std::array<double, 7>& a, const std::array<double, 7>& b) {
        for (std::size_t i = 0; i < a.size(); ++i)
            if (!(std::abs(a[i] - b[i]) <= 1e-9)) return false;
        return true;
    }
    Context& ctx_;
    Scored best_;
    std::vector<std::array<double, 7>> seen_;
};

Symmetry reflection(Context& ctx) {
    if (ctx.size() < 2) return none_for(ctx);
    Best best(ctx);
    CandidateSource source(ctx, stream_seed(ctx.options().seed, 1u));
    source.pairs([&](int j, int k) {
        const Vector3 d = ctx.centre(k) - ctx.centre(j);
        if (!(d.norm() > ctx.position_tolerance()) || !(d.norm() > 0.0)) return;  // coincident centres
        Symmetry K;
        K.kind = SymmetryKind::Reflection;
        K.normal = canonical_sign(d.normalized());
        K.point = 0.5 * (ctx.centre(j) + ctx.centre(k));
        const double offset = K.normal.dot(K.point) / ctx.diagonal();
        best.consider(K, {K.normal.x(), K.normal.y(), K.normal.z(), offset, 0.0, 0.0, 0.0});
    });
    return best.result();
}

Symmetry translation(Context& ctx) {
    if (ctx.size() < 2) return none_for(ctx);
    Best best(ctx);
    CandidateSource source(ctx, stream_seed(ctx.options().seed, 2u));
    source.pairs([&](int j, int k) {
        const Vector3 d = ctx.centre(k) - ctx.centre(j);
        // An offset within the position tolerance would let every part be its own partner.
        if (!(d.norm() > ctx.position_tolerance()) || !(d.norm() > 0.0)) return;
        Symmetry K;
        K.kind = SymmetryKind::Translation;
        K.offset = canonical_sign(d);
        const Vector3 o = K.offset / ctx.diagonal();
        best.consider(K, {o.x(), o.y(), o.z(), 0.0, 0.0, 0.0, 0.0});
    });
    return best.result();
}

Symmetry rotation(Context& ctx) {
    if (ctx.size() < 3) return none_for(ctx);
    Best best(ctx);
    CandidateSource source(ctx, stream_seed(ctx.options().seed, 3u));
    source.triples([&](int j, int k, int l) {
        const Vector3 cj = ctx.centre(j), ck = ctx.centre(k), cl = ctx.centre(l);
        const Vector3 a = ck - cj, b = cl - cj, n = a.cross(b);
        const double longest2 = std::max({a.squaredNorm(), b.squaredNorm(), (cl - ck).squaredNorm()});
        if (!(n.norm() > kCollinear * longest2)) return;  // near-collinear: no circle
        // The circle through the three centres: circumcentre and the normal of their plane.
        const Vector3 centre = cj + (a.squaredNorm() * b - b.squaredNorm() * a).cross(n) / (2.0 * n.squaredNorm());
        const Vector3 axis = n.normalized();
        // One candidate per pair of the three centres: the rotation about the circle's axis taking
        // one to the other. Among them is the arc between two neighbours, so for a ring of n parts a
        // triple containing two neighbours yields 2π/n; better() prefers it over its multiples.
        const std::array<std::pair<Vector3, Vector3>, 3> arcs{{{cj, ck}, {cj, cl}, {ck, cl}}};
        for (const auto& [from, to] : arcs) {
            if (!((to - from).norm() > ctx.position_tolerance())) continue;  // would be near the identity
            const Vector3 u = from - centre, v = to - centre;
            double angle = std::atan2(axis.dot(u.cross(v)), u.dot(v));  // (−π, π]
            Symmetry K;
            K.kind = SymmetryKind::Rotation;
            K.axis = angle < 0.0 ? Vector3(-axis) : axis;
            angle = std::abs(angle);
            K.angle = angle;
            K.centre = centre;  // the circumcentre, in the plane of the three centres
            const Vector3 foot = (centre - K.axis * K.axis.dot(centre)) / ctx.diagonal();  // one key per axis line
            best.consider(K, {K.axis.x(), K.axis.y(), K.axis.z(), foot.x(), foot.y(), foot.z(), K.angle});
        }
    });
    return best.result();
}

}  // namespace

Symmetry detect_reflection(const SymmetryInput& input, const SymmetryOptions& options) {
    Context ctx(input, options);
    return reflection(ctx);
}

Symmetry detect_translation(const SymmetryInput& input, const SymmetryOptions& options) {
    Context ctx(input, options);
    return translation(ctx);
}

Symmetry detect_rotation(const SymmetryInput& input, const SymmetryOptions& options) {
    Context ctx(input, options);
    return rotation(ctx);
}

Symmetry dominant_symmetry(const SymmetryInput& input, const SymmetryOptions& options) {
    Context ctx(input, options);
    if (ctx.size() < 2) return none_for(ctx);
    for (Symmetry (*detect)(Context&) : {&reflection, &translation, &rotation}) {
        Symmetry s = detect(ctx);
        if (s.kind != SymmetryKind::None && s.support >= options.min_support) return s;
    }
    return none_for(ctx);
}

}  // namespace shapeblend
