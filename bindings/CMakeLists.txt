# The Python module shapeblend._core, installed into the `shapeblend` package.
find_package(Python 3.11 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)
pybind11_add_module(_core module.cpp bind_errors.cpp bind_core.cpp bind_analysis.cpp bind_matching.cpp bind_morph.cpp bind_recombine.cpp bind_spherical.cpp bind_smooth.cpp
  bind_quality.cpp bind_correspondence.cpp bind_contour.cpp)
target_link_libraries(_core PRIVATE shapeblend_engine shapeblend_warnings)
install(TARGETS _core LIBRARY DESTINATION shapeblend)
