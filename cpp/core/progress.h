#pragma once
#include <functional>
#include <string>

#include "core/errors.h"

namespace shapeblend {

/// Progress callback: receives the finished fraction in [0, 1] and the stage name;
/// returns false to cancel the work (the engine then throws Cancelled).
using ProgressCallback = std::function<bool(double fraction, const std::string& stage)>;

/// Reports progress through an optional callback; throws Cancelled when it returns false.
class Progress {
public:
    explicit Progress(ProgressCallback callback = {}) : callback_(std::move(callback)) {}

    void report(double fraction, const std::string& stage) const {
        if (callback_ && !callback_(fraction, stage))
            throw Cancelled("cancelled by the caller during '" + stage + "'");
    }

private:
    ProgressCallback callback_;
};

}  // namespace shapeblend
