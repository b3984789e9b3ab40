#pragma once
/// The Python object shapeblend._core.ShapeAnalysis (bind_analysis.cpp), also taken by the morphs
/// that build on the analysis (bind_recombine.cpp).
#include "analysis/shape_analysis.h"

namespace shapeblend::python {

/// The analysis together with the options it was made with (to_bytes stores both).
struct BoundAnalysis {
    ShapeAnalysis analysis;
    AnalysisOptions options;
};

}  // namespace shapeblend::python
