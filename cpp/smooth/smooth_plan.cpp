#include "smooth/smooth_plan.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <tuple>
#include <utility>

#include "core/errors.h"
#include "morph/key_placement.h"

namespace shapeblend {

namespace {

/// The key interval holding T: k with t_k ≤ T ≤ t_{k+1}, and u = (T − t_k)/(t_{k+1} − t_k).
std::pair<std::size_t, double> interval(const std::vector<double>& times, double T) {
    std::size_t k = 0;
    while (k + 2 < times.size() && T >= times[k + 1]) ++k;
    const double span = times[k + 1] - times[k];
    return {k, span > 0.0 ? std::clamp((T - times[k]) / span, 0.0, 1.0) : 0.0};
}

/// The natural cubic spline through (times[k], values.row(k)) at T (seed 002's paths with λ = 0: C2 through
/// the keys, so a track through a middle key has no velocity jump; two keys: the straight line). values: n×4.
Eigen::RowVector4d spline_at(const std::vector<double>& times, const Eigen::Matrix<double, Eigen::Dynamic, 4>& values,
                             double T) {
    const auto n = static_cast<Eigen::Index>(times.size());
    Eigen::Matrix<double, Eigen::Dynamic, 4> M = Eigen::Matrix<double, Eigen::Dynamic, 4>::Zero(n, 4);  // y''
    if (n > 2) {
        Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n - 2, n - 2);
        Eigen::Matrix<double, Eigen::Dynamic, 4> r(n - 2, 4);
        for (Eigen::Index i = 1; i + 1 < n; ++i) {
            const double h0 = times[i] - times[i - 1], h1 = times[i + 1] - times[i];
            A(i - 1, i - 1) = (h0 + h1) / 3.0;
            if (i > 1) A(i - 1, i - 2) = h0 / 6.0;
            if (i + 2 < n) A(i - 1, i) = h1 / 6.0;
            r.row(i - 1) = (values.row(i + 1) - values.row(i)) / h1 - (values.row(i) - values.row(i - 1)) / h0;
        }
        M.middleRows(1, n - 2) = A.partialPivLu().solve(r);
    }
    const auto [k, u] = interval(times, T);
    const auto i = static_cast<Eigen::Index>(k);
    const double h = times[k + 1] - times[k];
    return (1.0 - u) * values.row(i) + u * values.row(i + 1) -
           h * h / 6.0 * ((1.0 - u) * (1.0 - (1.0 - u) * (1.0 - u)) * M.row(i) + u * (1.0 - u * u) * M.row(i + 1));
}

/// The size track of extents (log size and centre) along the keys, at T: exp and the centre.
template <typename Extent>
std::pair<double, Vector3> track_at(const std::vector<double>& times, const std::vector<Extent>& extents, double T) {
    Eigen::Matrix<double, Eigen::Dynamic, 4> values(static_cast<Eigen::Index>(extents.size()), 4);
    for (std::size_t k = 0; k < extents.size(); ++k)
        values.row(static_cast<Eigen::Index>(k)) << std::log(extents[k].size), extents[k].centre.transpose();
    const Eigen::RowVector4d at = spline_at(times, values, T);
    return {std::exp(at[0]), at.tail<3>().transpose()};
}

}  // namespace

KeyFrame SmoothPlan::frame_at(double T) const {
    const auto [k, u] = interval(key_times, T);
    const KeyFrame &a = frames[k], &b = frames[k + 1];
    KeyFrame f;
    std::tie(f.size, f.centre) = track_at(key_times, frames, T);
    f.turn = a.turn.isApprox(b.turn, 1e-15) ? a.turn : Matrix3(a.turn * partial_turn(a.turn.transpose() * b.turn, u));
    return f;
}

void SmoothPlan::evaluate(const Surface& s, const std::vector<double>& at, RowMatrixX3d& out) const {
    if (!detail_transfer) return shapeblend::slice(s.imesh, at, out);
    RowMatrixX3d base, detail;
    shapeblend::slice(s.imesh, at, base);
    shapeblend::slice(s.detail_mesh, at, detail);
    add_detail(*s.frames, base, detail, out);
}

void SmoothPlan::slice(double T, float* out, float* progress) const {
    if (!std::isfinite(T) || T < 0.0 || T > 1.0)
        throw InvalidInput("blend value " + std::to_string(T) + " is outside [0, 1] (0 = the first key, 1 = the last)");
    Eigen::Map<RowMatrixX3f> positions(out, vertex_count, 3);
    const auto key = std::find(key_times.begin(), key_times.end(), T);
    const bool exact = warp.control.empty() && key != key_times.end();
    RowMatrixX3d X, normalized(exact ? 0 : vertex_count, 3);
    std::vector<std::vector<double>> progressed(surfaces.size());
    for (std::size_t i = 0; i < surfaces.size(); ++i) {  // the normalized forms (or, at a key's time, the key)
        const Surface& s = surfaces[i];
        progressed[i] = vertex_progress(warp, warp_coordinates.middleRows(s.first, s.count), T);
        const std::vector<double>& at = progressed[i];
        if (exact) {
            positions.middleRows(s.first, s.count) = s.keys[static_cast<std::size_t>(key - key_times.begin())].cast<float>();
        } else {
            evaluate(s, at, X);
            normalized.middleRows(s.first, s.count) = X;
        }
        if (progress)
            for (int v = 0; v < s.count; ++v) progress[s.first + v] = static_cast<float>(at[static_cast<std::size_t>(v)]);
    }
    if (!exact) {
        if (renormalize) {  // the size track: the slice's own extent onto the keys' geometric one
            const SurfaceExtent e = surface_extent(normalized, triangles);
            const auto [size, centre] = track_at(key_times, key_extents, T);
            if (e.size > 0.0)
                normalized = ((normalized.rowwise() - e.centre.transpose()) * (size / e.size)).rowwise() + centre.transpose();
        }
        const bool uniform = warp.control.empty();
        const KeyFrame at_T = frame_at(T);
        for (std::size_t i = 0; i < surfaces.size(); ++i) {
            const Surface& s = surfaces[i];
            for (int v = 0; v < s.count; ++v) {
                const KeyFrame f = uniform ? at_T : frame_at(progressed[i][static_cast<std::size_t>(v)]);
                const Vector3 n = normalized.row(s.first + v).transpose();
                positions.row(s.first + v) = (f.turn * n * f.size + f.centre).transpose().cast<float>();
            }
        }
    }
    const KeyFrame now = frame_at(T);
    for (const KeptPart& part : kept) {  // §7: each side of T = 0.5 shows its own, carried along
        const bool shown = (part.shape == 0) == (T <= 0.5);
        auto rows = positions.middleRows(part.first, part.output.rows());
        if (progress) std::fill(progress + part.first, progress + part.first + part.output.rows(), static_cast<float>(T));
        if (T == key_times[static_cast<std::size_t>(part.shape)]) {  // on its own key: bit for bit
            if (shown) rows = part.output.cast<float>();
            else rows.rowwise() = part.centroid.transpose().cast<float>();
            continue;
        }
        // Moved as its carrier moves, turned and scaled with the model about it (the key's frame to T's).
        const KeyFrame& own = frames[static_cast<std::size_t>(part.shape)];
        const Matrix3 M = now.turn * own.turn.transpose() * (now.size / own.size);
        const Vector3 from = part.carrier < 0 ? own.centre : part.carrier_at_key;
        const Vector3 to = part.carrier < 0 ? now.centre : Vector3(positions.row(part.carrier).cast<double>().transpose());
        if (shown) rows = (((part.output.rowwise() - from.transpose()) * M.transpose()).rowwise() + to.transpose()).cast<float>();
        else rows.rowwise() = (M * (part.centroid - from) + to).transpose().cast<float>();
    }
}

}  // namespace shapeblend
