#include "smooth/interpolator.h"

#include <Eigen/Eigenvalues>
#include <Eigen/IterativeLinearSolvers>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <future>
#include <numeric>
#include <set>
#include <string>
#include <thread>

#include "core/errors.h"
#include "core/timing.h"

namespace shapeblend {
namespace {

/// (shift I + λK) for the t-modes: one sparse matrix whose diagonal is reset per mode, solved by
/// Eigen's conjugate gradients (diagonal preconditioner). λK = 0: a division.
class ShiftedSolver {
public:
    ShiftedSolver(const SparseMatrix& lambda_k, const InterpolatorOptions& options) {
        if (lambda_k.nonZeros() == 0) return;
        SparseMatrix identity(lambda_k.rows(), lambda_k.cols());
        identity.setIdentity();
        matrix_ = lambda_k + identity;  // every diagonal entry in the pattern
        matrix_.makeCompressed();
        for (Eigen::Index v = 0; v < matrix_.outerSize(); ++v)
            for (SparseMatrix::InnerIterator it(matrix_, v); it; ++it)
                if (it.row() == it.col()) diagonal_.push_back(&it.valueRef()), base_.push_back(it.value() - 1.0);
        cg_.setTolerance(options.tolerance);
        cg_.setMaxIterations(options.max_iterations);
    }
    void shift(double value) {
        shift_ = value;
        if (diagonal_.empty()) return;
        for (std::size_t i = 0; i < diagonal_.size(); ++i) *diagonal_[i] = base_[i] + value;
        cg_.compute(matrix_);
    }
    /// Solves every column of B (#V×c); adds the iterations to `iterations`.
    Eigen::MatrixXd solve(const Eigen::MatrixXd& B, int& iterations) {
        if (diagonal_.empty()) return B / shift_;
        Eigen::MatrixXd Y(B.rows(), B.cols());
        for (Eigen::Index c = 0; c < B.cols(); ++c) {
            if (B.col(c).squaredNorm() == 0.0) {
                Y.col(c).setZero();
                continue;
            }
            Y.col(c) = cg_.solve(B.col(c));
            iterations += static_cast<int>(cg_.iterations());
            if (cg_.info() != Eigen::Success)
                throw Error("the I-mesh solve did not converge (" + std::to_string(cg_.iterations()) +
                            " conjugate-gradient iterations, error " + std::to_string(cg_.error()) +
                            "); lower surface_smoothness or raise the iteration limit");
        }
        return Y;
    }

private:
    double shift_ = 1.0;
    SparseMatrix matrix_;
    std::vector<double*> diagonal_;
    std::vector<double> base_;
    Eigen::ConjugateGradient<SparseMatrix, Eigen::Lower | Eigen::Upper> cg_;
};

/// Calls fn(solver, j, iterations, thread) for every t-mode j, on two threads when the machine has
/// them (the modes are independent; each thread has its own solver, shifted per mode).
template <class Fn>
int for_each_mode(const SparseMatrix& lambda_k, const InterpolatorOptions& options, const Eigen::VectorXd& shifts,
                  int threads, Fn&& fn) {
    const int F = static_cast<int>(shifts.size());
    std::vector<int> iterations(static_cast<std::size_t>(threads), 0);
    const auto work = [&](int t) {
        ShiftedSolver solver(lambda_k, options);
        for (int j = t; j < F; j += threads) {
            solver.shift(shifts(j));
            fn(solver, j, iterations[t], t);
        }
    };
    if (threads == 1) {
        work(0);
    } else {
        auto other = std::async(std::launch::async, work, 1);
        work(0);
        other.get();
    }
    return std::accumulate(iterations.begin(), iterations.end(), 0);
}

/// A #V×3 row-major matrix as the 3V-vector of its storage, and back.
Eigen::Map<const Eigen::VectorXd> flat(const RowMatrixX3d& X) { return {X.data(), X.size()}; }
Eigen::MatrixXd columns(const double* flat, Eigen::Index V) {  // 3V storage → #V×3 column-major
    return Eigen::Map<const RowMatrixX3d>(flat, V, 3);
}

/// Catmull-Rom (cardinal, tension 0) spline through v at t = 0, 1/3, 2/3, 1, one-sided end tangents.
double cardinal(const std::array<double, 4>& v, double t) {
    constexpr double h = 1.0 / 3.0;
    t = std::clamp(t, 0.0, 1.0);
    const int s = std::min(2, static_cast<int>(t / h));
    const double u = (t - s * h) / h;
    const auto tangent = [&](int i) {
        if (i == 0) return (v[1] - v[0]) / h;
        if (i == 3) return (v[3] - v[2]) / h;
        return (v[i + 1] - v[i - 1]) / (2 * h);
    };
    const double u2 = u * u, u3 = u2 * u;
    return (2 * u3 - 3 * u2 + 1) * v[s] + (u3 - 2 * u2 + u) * h * tangent(s) + (-2 * u3 + 3 * u2) * v[s + 1] +
           (u3 - u2) * h * tangent(s + 1);
}

std::array<double, 4> bernstein(double x) {
    const double y = 1.0 - x;
    return {y * y * y, 3 * x * y * y, 3 * x * x * y, x * x * x};
}

/// The four values at t = 0, 1/3, 2/3, 1 of P(x̂, ·) (the spline is linear in its values).
std::array<double, 4> warp_values(const Warp& warp, const Vector3& x) {
    const std::array<double, 4> bx = bernstein(std::clamp(x.x(), 0.0, 1.0)), by = bernstein(std::clamp(x.y(), 0.0, 1.0)),
                                bz = bernstein(std::clamp(x.z(), 0.0, 1.0));
    std::array<double, 4> out{0, 0, 0, 0};
    for (int a = 0; a < 4; ++a)
        for (int b = 0; b < 4; ++b)
            for (int c = 0; c < 4; ++c) {
                const double w = bx[a] * by[b] * bz[c];
                const double* p = warp.control.data() + ((a * 4 + b) * 4 + c) * 4;
                for (int m = 0; m < 4; ++m) out[m] += w * p[m];
            }
    return out;
}

}  // namespace

SparseMatrix umbrella_operator(int vertex_count, const RowMatrixX3i& triangles,
                               const std::vector<std::array<int, 2>>& sharp_edges,
                               const std::vector<std::array<int, 2>>& ignored_edges) {
    std::vector<std::pair<int, int>> ignored;  // sorted, for binary search
    for (const auto& e : ignored_edges) ignored.push_back({std::min(e[0], e[1]), std::max(e[0], e[1])});
    std::sort(ignored.begin(), ignored.end());
    std::vector<std::vector<int>> neighbours(static_cast<std::size_t>(vertex_count));
    for (Eigen::Index t = 0; t < triangles.rows(); ++t)
        for (int k = 0; k < 3; ++k) {
            const int a = triangles(t, k), b = triangles(t, (k + 1) % 3);
            if (!ignored.empty() && std::binary_search(ignored.begin(), ignored.end(), std::pair{std::min(a, b), std::max(a, b)}))
                continue;
            neighbours[a].push_back(b), neighbours[b].push_back(a);
        }
    std::set<std::pair<int, int>> sharp;
    for (const auto& e : sharp_edges) sharp.insert({std::min(e[0], e[1]), std::max(e[0], e[1])});
    std::vector<Eigen::Triplet<double>> entries;
    for (int v = 0; v < vertex_count; ++v) {
        std::vector<int>& n = neighbours[v];
        std::sort(n.begin(), n.end());
        n.erase(std::unique(n.begin(), n.end()), n.end());
        std::vector<int> crease;
        for (const int u : n)
            if (sharp.count({std::min(u, v), std::max(u, v)})) crease.push_back(u);
        const std::vector<int>* ring = crease.empty() ? &n : crease.size() == 2 ? &crease : nullptr;
        if (!ring || ring->empty()) continue;  // a corner, an end of a crease (or an isolated vertex)
        entries.emplace_back(v, v, 1.0);
        for (const int u : *ring) entries.emplace_back(v, u, -1.0 / static_cast<double>(ring->size()));
    }
    SparseMatrix U(vertex_count, vertex_count);
    U.setFromTriplets(entries.begin(), entries.end());
    return U;
}

Layers make_layers(const std::vector<double>& key_t, int layer_count) {
    const int n = static_cast<int>(key_t.size());
    if (n < 2) throw InvalidInput("the smooth blend needs at least two key shapes");
    if (key_t.front() != 0.0 || key_t.back() != 1.0)
        throw InvalidInput("key times must start at 0 and end at 1 (the first and the last key shape)");
    for (int k = 1; k < n; ++k)
        if (!(key_t[k] > key_t[k - 1]))
            throw InvalidInput("key times must be strictly ascending, got " + std::to_string(key_t[k - 1]) + " then " +
                               std::to_string(key_t[k]));
    if (layer_count < std::max(3, n))
        throw InvalidInput("layers is " + std::to_string(layer_count) + "; it must be at least 3 and at least the " +
                           "number of key shapes (" + std::to_string(n) + ")");
    Layers layers;
    layers.t.resize(static_cast<std::size_t>(layer_count));
    for (int l = 0; l < layer_count; ++l) layers.t[l] = static_cast<double>(l) / (layer_count - 1);
    std::vector<int> owner(static_cast<std::size_t>(layer_count), -1);
    for (int k = 0; k < n; ++k) {
        const int l = static_cast<int>(std::lround(key_t[k] * (layer_count - 1)));
        if (owner[l] >= 0)
            throw InvalidInput("key times " + std::to_string(key_t[owner[l]]) + " and " + std::to_string(key_t[k]) +
                               " fall on the same of " + std::to_string(layer_count) + " layers; raise layers");
        owner[l] = k, layers.t[l] = key_t[k];
        layers.key_layer.push_back(l);
    }
    return layers;
}

void check_interpolator_options(const InterpolatorOptions& options) {
    if (!(options.surface_smoothness >= 0.0) || !std::isfinite(options.surface_smoothness))
        throw InvalidInput("surface_smoothness must be a finite number >= 0, got " +
                           std::to_string(options.surface_smoothness));
    if (!(options.tolerance > 0.0) || options.max_iterations < 1)
        throw InvalidInput("the I-mesh solve needs a positive tolerance and at least one iteration");
}

namespace {

/// The blending-axis energy Σ q_l |D2_l x|² of §2.3 (non-uniform three-point second differences at the
/// interior layers, q_l their quadrature weights) over the free layers, diagonalized: M_ff Q = D Q Λ
/// with Qᵀ D Q = I, D the surface term's quadrature weights, so the modes (Λ_j + λK) y_j = (Qᵀ b)_j
/// decouple.
struct TModes {
    Eigen::MatrixXd M;               ///< L×L: the energy over all layers
    std::vector<int> free_layers;    ///< the layers without a key
    std::vector<int> free_of;        ///< #L: index among free_layers, −1 for a key's layer
    Eigen::MatrixXd Q;               ///< F×F modes
    Eigen::VectorXd Lambda;          ///< F eigenvalues
    int count() const { return static_cast<int>(free_layers.size()); }
};

TModes t_modes(const Layers& layers, const std::vector<int>& free_layers, const std::vector<int>& free_of) {
    const int L = static_cast<int>(layers.t.size());
    const std::vector<double>& t = layers.t;
    TModes modes;
    modes.free_layers = free_layers, modes.free_of = free_of;
    const int F = modes.count();
    modes.M = Eigen::MatrixXd::Zero(L, L);
    for (int l = 1; l + 1 < L; ++l) {
        const double h0 = t[l] - t[l - 1], h1 = t[l + 1] - t[l], q = 0.5 * (h0 + h1);
        const Eigen::Vector3d d(2.0 / (h0 * (h0 + h1)), -2.0 / (h0 * h1), 2.0 / (h1 * (h0 + h1)));
        modes.M.block<3, 3>(l - 1, l - 1) += q * d * d.transpose();
    }
    Eigen::MatrixXd Mff(F, F);
    Eigen::VectorXd quadrature(F);
    for (int i = 0; i < F; ++i) {
        const int l = free_layers[i];
        for (int j = 0; j < F; ++j) Mff(i, j) = modes.M(l, free_layers[j]);
        quadrature(i) = 0.5 * (t[std::min(l + 1, L - 1)] - t[std::max(l - 1, 0)]);
    }
    const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> solver(Mff, quadrature.asDiagonal().toDenseMatrix());
    modes.Q = solver.eigenvectors();
    modes.Lambda = solver.eigenvalues();
    return modes;
}

/// The constraints' measure rows C and force rows G (#V×m each, one column per constraint) and the
/// free layer of each. \throws InvalidInput for constraints on a key's layer or out of range.
void constraint_rows(const std::vector<LayerConstraint>& constraints, const TModes& modes, Eigen::Index V,
                     SparseMatrix& C, SparseMatrix& G, std::vector<int>& constraint_free) {
    const int m = static_cast<int>(constraints.size());
    const int L = static_cast<int>(modes.free_of.size());
    C.resize(V, m), G.resize(V, m);
    constraint_free.resize(static_cast<std::size_t>(m));
    std::vector<Eigen::Triplet<double>> measure, force;
    for (int i = 0; i < m; ++i) {
        const LayerConstraint& c = constraints[i];
        if (c.layer < 0 || c.layer >= L || modes.free_of[c.layer] < 0)
            throw InvalidInput("a control constraint is on layer " + std::to_string(c.layer) +
                               ", which is a key shape's or out of range; constraints go between the keys");
        if (c.weights.size() != c.vertices.size() || c.force_weights.size() != c.force_vertices.size() || c.vertices.empty())
            throw InvalidInput("a control constraint needs vertices and one weight per vertex");
        for (const std::vector<int>* ids : {&c.vertices, &c.force_vertices})
            for (const int v : *ids)
                if (v < 0 || v >= V)
                    throw InvalidInput("a control constraint names vertex " + std::to_string(v) + " of a surface with " +
                                       std::to_string(V));
        constraint_free[i] = modes.free_of[c.layer];
        for (std::size_t e = 0; e < c.vertices.size(); ++e) measure.emplace_back(c.vertices[e], i, c.weights[e]);
        const bool own = c.force_vertices.empty();
        const std::vector<int>& fv = own ? c.vertices : c.force_vertices;
        const std::vector<double>& fw = own ? c.weights : c.force_weights;
        for (std::size_t e = 0; e < fv.size(); ++e) force.emplace_back(fv[e], i, fw[e]);
    }
    C.setFromTriplets(measure.begin(), measure.end());
    G.setFromTriplets(force.begin(), force.end());
}

/// X = X0 + A⁻¹ Gᵀ α with C X = target: the constraints' residuals on the unconstrained solution
/// (Xfree, 3V × F), the multipliers α from the m×m system S α = residual, their effect added.
void apply_constraints(const std::vector<LayerConstraint>& constraints, const std::vector<int>& constraint_free,
                       const SparseMatrix& lambda_k, const SparseMatrix& G, const TModes& modes, const Eigen::MatrixXd& S,
                       const InterpolatorOptions& options, int threads, Eigen::Index V, Eigen::MatrixXd& Ymodes,
                       Eigen::MatrixXd& Xfree, InterpolatorReport& r) {
    const int m = static_cast<int>(constraints.size());
    Eigen::MatrixXd residual(m, 3);
    for (int i = 0; i < m; ++i) {
        const LayerConstraint& c = constraints[i];
        const Eigen::Map<const RowMatrixX3d> X0(Xfree.col(constraint_free[i]).data(), V, 3);
        Vector3 value = Vector3::Zero();
        for (std::size_t e = 0; e < c.vertices.size() && !c.displacement; ++e)
            value += c.weights[e] * X0.row(c.vertices[e]).transpose();
        residual.row(i) = (c.target - value).transpose();
    }
    const Eigen::MatrixXd alpha = S.fullPivLu().solve(residual);
    r.iterations += for_each_mode(lambda_k, options, modes.Lambda, threads, [&](ShiftedSolver& solver, int j, int& iterations, int) {
        Eigen::MatrixXd scaled = alpha;
        for (int i = 0; i < m; ++i) scaled.row(i) *= modes.Q(constraint_free[i], j);
        const Eigen::MatrixXd W = solver.solve(Eigen::MatrixXd(G * scaled), iterations);
        Eigen::Map<RowMatrixX3d>(Ymodes.col(j).data(), V, 3) = W;
    });
    Xfree.noalias() += Ymodes * modes.Q.transpose();
}

}  // namespace

IMesh solve_imesh(const SparseMatrix& U, const Layers& layers, const std::vector<RowMatrixX3d>& keys,
                  const std::vector<LayerConstraint>& constraints, const InterpolatorOptions& options,
                  InterpolatorReport* report) {
    check_interpolator_options(options);
    InterpolatorReport local;
    InterpolatorReport& r = report ? *report : local;
    auto t0 = Clock::now();
    const int L = static_cast<int>(layers.t.size());
    const Eigen::Index V = U.rows();
    IMesh mesh;
    mesh.layers = layers;
    mesh.X.assign(static_cast<std::size_t>(L), RowMatrixX3d());
    std::vector<int> free_of(static_cast<std::size_t>(L), -1), free_layers;
    for (std::size_t k = 0; k < keys.size(); ++k) mesh.X[layers.key_layer[k]] = keys[k];
    for (int l = 0; l < L; ++l)
        if (mesh.X[l].size() == 0) free_of[l] = static_cast<int>(free_layers.size()), free_layers.push_back(l);
    const int F = static_cast<int>(free_layers.size());
    r.free_layers = F;
    if (F == 0) return mesh;

    // The t-modes, and the surface term λK = λ UᵀU.
    const TModes modes = t_modes(layers, free_layers, free_of);
    const Eigen::MatrixXd& Q = modes.Q;
    const SparseMatrix lambda_k = options.surface_smoothness > 0.0
                                      ? SparseMatrix(options.surface_smoothness * SparseMatrix(U.transpose() * U))
                                      : SparseMatrix(V, V);
    r.ms_modes = ms_since(t0);

    // b_f = −Σ_c M_fc X_c, in mode space B_j = Σ_f Q_fj b_f: one product of the stacked layers
    // (columns of 3V values each).
    t0 = Clock::now();
    const int n = static_cast<int>(keys.size());
    Eigen::MatrixXd key_columns(3 * V, n), Mfc(F, n);
    for (int k = 0; k < n; ++k) {
        key_columns.col(k) = flat(keys[k]);
        for (int i = 0; i < F; ++i) Mfc(i, k) = modes.M(free_layers[i], layers.key_layer[k]);
    }
    const Eigen::MatrixXd B = -(key_columns * (Mfc.transpose() * Q));
    const int m = static_cast<int>(constraints.size());
    r.constraints = m;
    SparseMatrix C, G;
    std::vector<int> constraint_free;
    constraint_rows(constraints, modes, V, C, G, constraint_free);
    // Every mode: its unconstrained solution, and the constraints' response C A⁻¹ Gᵀ summed over the modes.
    const int threads = F > 1 && lambda_k.nonZeros() > 0 && std::thread::hardware_concurrency() > 1 ? 2 : 1;
    Eigen::MatrixXd Ymodes(3 * V, F);
    std::vector<Eigen::MatrixXd> S_of(static_cast<std::size_t>(threads), Eigen::MatrixXd::Zero(m, m));
    r.iterations += for_each_mode(lambda_k, options, modes.Lambda, threads, [&](ShiftedSolver& solver, int j, int& iterations, int t) {
        const Eigen::MatrixXd Y = solver.solve(columns(B.col(j).data(), V), iterations);
        Eigen::Map<RowMatrixX3d>(Ymodes.col(j).data(), V, 3) = Y;
        if (m == 0) return;
        const Eigen::MatrixXd Z = solver.solve(Eigen::MatrixXd(G), iterations);
        const Eigen::MatrixXd CtZ = Eigen::MatrixXd(C.transpose() * Z);
        for (int a = 0; a < m; ++a)
            for (int b = 0; b < m; ++b) S_of[t](a, b) += Q(constraint_free[a], j) * Q(constraint_free[b], j) * CtZ(a, b);
    });
    Eigen::MatrixXd S = S_of[0];
    for (int t = 1; t < threads; ++t) S += S_of[t];
    Eigen::MatrixXd Xfree = Ymodes * Q.transpose();  // 3V × F
    r.ms_solve = ms_since(t0);

    if (m > 0) {
        t0 = Clock::now();
        apply_constraints(constraints, constraint_free, lambda_k, G, modes, S, options, threads, V, Ymodes, Xfree, r);
        r.ms_constraints = ms_since(t0);
    }
    for (int i = 0; i < F; ++i) mesh.X[free_layers[i]] = Eigen::Map<const RowMatrixX3d>(Xfree.col(i).data(), V, 3);
    return mesh;
}

Warp Warp::uniform() {
    Warp w;
    w.control.resize(256);
    for (int i = 0; i < 256; ++i) w.control[i] = static_cast<double>(i % 4) / 3.0;
    return w;
}

Warp Warp::sweep(int axis, double strength) {
    if (axis < 0 || axis > 2) throw InvalidInput("the sweep axis must be 0 (x), 1 (y) or 2 (z), got " + std::to_string(axis));
    if (!(std::abs(strength) < 1.0))
        throw InvalidInput("the sweep strength must be in (-1, 1), got " + std::to_string(strength));
    Warp w = uniform();
    for (int a = 0; a < 4; ++a)
        for (int b = 0; b < 4; ++b)
            for (int c = 0; c < 4; ++c) {
                const int i = axis == 0 ? a : axis == 1 ? b : c;
                const double lead = strength * (1.0 - 2.0 * i / 3.0) / 3.0;  // +s/3 at the low end, −s/3 at the high end
                for (int m = 1; m <= 2; ++m) w.control[((a * 4 + b) * 4 + c) * 4 + m] -= lead;
            }
    return w;
}

void check_warp(const Warp& warp) {
    if (warp.control.empty()) return;
    if (warp.control.size() != 256)
        throw InvalidInput("the warp needs 4×4×4×4 = 256 control values (Bernstein x, y, z × t = 0, 1/3, 2/3, 1), got " +
                           std::to_string(warp.control.size()));
    for (std::size_t i = 0; i < 256; ++i) {
        const double v = warp.control[i];
        if (!std::isfinite(v)) throw InvalidInput("the warp's control value " + std::to_string(i) + " is not finite");
        if ((i % 4 == 0 && v != 0.0) || (i % 4 == 3 && v != 1.0))
            throw InvalidInput("the warp must map t = 0 to 0 and t = 1 to 1 everywhere (eq. 9 is end-point "
                               "interpolating); control value " + std::to_string(i) + " is " + std::to_string(v));
    }
}

std::vector<double> vertex_progress(const Warp& warp, const RowMatrixX3d& normalized, double T) {
    std::vector<double> progress(static_cast<std::size_t>(normalized.rows()), T);
    if (warp.control.empty()) return progress;
    constexpr int kSteps = 96;
    for (Eigen::Index v = 0; v < normalized.rows(); ++v) {
        const std::array<double, 4> values = warp_values(warp, normalized.row(v).transpose());
        double lo = 0.0, p_lo = cardinal(values, 0.0) - T;
        double hi = 1.0;
        bool bracket = p_lo >= 0.0;
        if (bracket) hi = 0.0;
        for (int s = 1; s <= kSteps && !bracket; ++s) {  // the first crossing
            const double x = static_cast<double>(s) / kSteps, p = cardinal(values, x) - T;
            if (p >= 0.0) bracket = true, hi = x;
            else lo = x, p_lo = p;
        }
        if (!bracket) {
            progress[v] = 1.0;
            continue;
        }
        for (int it = 0; it < 40 && hi - lo > 1e-12; ++it) {
            const double mid = 0.5 * (lo + hi);
            (cardinal(values, mid) - T < 0.0 ? lo : hi) = mid;
        }
        progress[v] = hi;
    }
    return progress;
}

void slice(const IMesh& mesh, const std::vector<double>& progress, RowMatrixX3d& out) {
    const std::vector<double>& t = mesh.layers.t;
    const Eigen::Index V = mesh.X.front().rows();
    out.resize(V, 3);
    for (Eigen::Index v = 0; v < V; ++v) {
        const double p = std::clamp(progress[v], 0.0, 1.0);
        const int l = std::clamp(static_cast<int>(std::upper_bound(t.begin(), t.end(), p) - t.begin()) - 1, 0,
                                 static_cast<int>(t.size()) - 2);
        const double u = (p - t[l]) / (t[l + 1] - t[l]);
        out.row(v) = (1.0 - u) * mesh.X[l].row(v) + u * mesh.X[l + 1].row(v);
    }
}

}  // namespace shapeblend
