#include "smooth/smooth_plan.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/errors.h"

namespace shapeblend {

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
    RowMatrixX3d X;
    for (const Surface& s : surfaces) {
        const std::vector<double> at = vertex_progress(warp, warp_coordinates.middleRows(s.first, s.count), T);
        if (warp.control.empty() && key != key_times.end()) {
            positions.middleRows(s.first, s.count) = s.keys[static_cast<std::size_t>(key - key_times.begin())].cast<float>();
        } else {
            evaluate(s, at, X);
            positions.middleRows(s.first, s.count) = X.cast<float>();
        }
        if (progress)
            for (int v = 0; v < s.count; ++v) progress[s.first + v] = static_cast<float>(at[static_cast<std::size_t>(v)]);
    }
    for (const KeptPart& part : kept) {  // §7: each side of T = 0.5 shows its own, carried along
        const bool shown = (part.shape == 0) == (T <= 0.5);
        const Eigen::RowVector3d moved =  // (none on its own key: that key stays bit for bit)
            part.carrier < 0 || T == key_times[static_cast<std::size_t>(part.shape)]
                ? Eigen::RowVector3d::Zero()
                : Eigen::RowVector3d(positions.row(part.carrier).cast<double>() - part.carrier_at_key.transpose());
        auto rows = positions.middleRows(part.first, part.output.rows());
        if (shown) rows = (part.output.rowwise() + moved).cast<float>();
        else rows.rowwise() = (part.centroid.transpose() + moved).cast<float>();
        if (progress) std::fill(progress + part.first, progress + part.first + part.output.rows(), static_cast<float>(T));
    }
}

}  // namespace shapeblend
