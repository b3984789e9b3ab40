# The engine's GoogleTest suite: one executable (compile time on 2 cores), one file per engine
# area, tiny analytic meshes from generators.h and files in data/. Debian's libgtest-dev.
find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(shapeblend_tests
  test_shape.cpp
  test_geometry.cpp
  test_mesh_topology.cpp
  test_spatial.cpp
  test_components.cpp
  test_normalization.cpp
  test_matching.cpp
  test_alignment.cpp
  test_vertex_correspondence.cpp
  test_relink.cpp
  test_vertex_blend.cpp
  test_mesh_file.cpp
  test_sampling.cpp
  test_contacts.cpp
  test_hierarchy.cpp
  test_segmentation.cpp
  test_symmetry.cpp
  test_shape_analysis.cpp
  test_recombine_morph.cpp
  test_recombine_schedule.cpp
  test_spherical_parameterization.cpp
  test_spherical_overlay.cpp
  test_hole_filling.cpp
  test_spherical_blend.cpp
  test_smooth_blend.cpp
  test_plans.cpp
  test_morph_quality.cpp
  test_skeleton_surface.cpp
  test_correspondence.cpp
  test_source_topology.cpp
  test_contour_blend.cpp)
target_include_directories(shapeblend_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(shapeblend_tests PRIVATE SHAPEBLEND_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
target_link_libraries(shapeblend_tests PRIVATE shapeblend_engine shapeblend_warnings GTest::gtest_main)

# One CTest test per TEST(); discovered when ctest runs, so a build never executes the binary.
gtest_discover_tests(shapeblend_tests
  DISCOVERY_MODE PRE_TEST
  DISCOVERY_TIMEOUT 60
  PROPERTIES TIMEOUT 400 LABELS engine)  # the generated creatures take 2-3 min each under ASan on a busy machine
# CGAL's Arrangement_on_surface_2 (the overlay's oracle) casts DCEL records to their derived types in
# its headers, which UBSan's vptr check rejects; the rest of the sanitizers stay on for this file.
if(SHAPEBLEND_SANITIZE)
  set_source_files_properties(test_spherical_overlay.cpp PROPERTIES COMPILE_OPTIONS "-fno-sanitize=vptr")
endif()
