#pragma once
/// Wall-clock stage times of the reports (milliseconds).
#include <chrono>

namespace shapeblend {

using Clock = std::chrono::steady_clock;

inline double ms_since(Clock::time_point start) {
    return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

}  // namespace shapeblend
