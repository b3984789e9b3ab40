#pragma once
/// 1-to-4 subdivision of the I-mesh (seed 002 §2.1 step 2, Fig. 6): every triangle into four
/// through its edge midpoints, the connectivity of Loop's scheme. New points start at the
/// midpoints (the optimization places them): a midpoint of a key's contour edge stays on that key
/// (fixed, so the slice at the key is its polygon), a midpoint of a sharp edge splits it into two
/// sharp edges (§2.4.2), all other midpoints are free.
#include "contour/contour_imesh.h"

namespace shapeblend {

/// One level of subdivision: #F → 4 #F triangles, #N + #E vertices.
ContourIMesh subdivide(const ContourIMesh& mesh);

}  // namespace shapeblend
