# The engine: one static library, folders by responsibility, includes rooted at cpp/
# (`#include "core/shape.h"`). Imports flow core <- analysis <- matching <- layout <- morph;
# quality/ (the quality benchmark's measurements and test surfaces) uses core only.
add_library(shapeblend_engine STATIC
  core/shape.cpp core/geometry.cpp core/spatial.cpp core/mesh_file.cpp core/mesh_topology.cpp
  core/sphere_predicates.cpp
  analysis/components.cpp analysis/normalization.cpp analysis/eigen_transform.cpp analysis/sampling.cpp
  analysis/contacts.cpp analysis/segmentation.cpp analysis/symmetry.cpp analysis/hierarchy.cpp
  analysis/shape_analysis.cpp analysis/serialization.cpp
  matching/part_matching.cpp matching/alignment.cpp
  layout/relink.cpp
  morph/pair_preparation.cpp morph/vertex_correspondence.cpp morph/key_placement.cpp morph/vertex_blend.cpp
  recombine/node_frames.cpp recombine/hierarchy_matching.cpp recombine/switch_order.cpp
  recombine/contact_enforcement.cpp recombine/recombine.cpp recombine/contact_gaps.cpp
  spherical/spherical_parameterization.cpp
  spherical/spherical_overlay.cpp
  spherical/hole_filling.cpp spherical/part_normalization.cpp spherical/corner_maps.cpp
  spherical/spherical_blend.cpp spherical/source_topology.cpp
  smooth/shared_surface.cpp smooth/interpolator.cpp smooth/detail_transfer.cpp smooth/smooth_blend.cpp smooth/smooth_plan.cpp
  contour/contour_set.cpp contour/loop_pairing.cpp contour/initial_imesh.cpp contour/imesh_subdivision.cpp
  contour/imesh_optimization.cpp contour/imesh_slice.cpp contour/contour_blend.cpp
  quality/morph_quality.cpp quality/skeleton_surface.cpp
  correspondence/corner_table.cpp correspondence/geodesics.cpp correspondence/extremities.cpp
  correspondence/feature_matching.cpp correspondence/orbifold_tutte.cpp correspondence/orbifold_flow.cpp
  correspondence/cross_map.cpp correspondence/cross_parameterization.cpp)
target_include_directories(shapeblend_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(shapeblend_engine
  PUBLIC Eigen3::Eigen
  PRIVATE CGAL::CGAL OpenMeshCore shapeblend_warnings)
