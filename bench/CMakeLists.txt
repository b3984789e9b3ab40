# Engine benchmarks (Google Benchmark, Debian libbenchmark-dev). Built with
# -DSHAPEBLEND_BUILD_BENCHMARKS=ON; bench/run.sh builds and runs everything.
find_package(benchmark REQUIRED)

# The paper-sized sample pair is written as OBJ files by samples.py (numpy only) at build time,
# so the C++ benchmark reads exactly the meshes the add-on builds (plane_pair()).
if(EXISTS /usr/bin/python3)
  set(_bench_python /usr/bin/python3)  # Debian's Python with python3-numpy (the one Blender embeds)
else()
  find_program(_bench_python NAMES python3 REQUIRED)
endif()
set(SHAPEBLEND_BENCH_PYTHON "${_bench_python}" CACHE FILEPATH "Python with numpy that writes the sample OBJ files")

set(_samples_dir ${CMAKE_CURRENT_BINARY_DIR}/samples)
set(_samples ${_samples_dir}/light_plane.obj ${_samples_dir}/airliner.obj)
foreach(n 1000 4000 16000 25000 64000 100000)  # write_samples.py SCALING_VERTICES
  list(APPEND _samples ${_samples_dir}/blob_${n}.obj ${_samples_dir}/box_${n}.obj)
endforeach()
add_custom_command(
  OUTPUT ${_samples}
  COMMAND ${SHAPEBLEND_BENCH_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/write_samples.py ${_samples_dir}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/write_samples.py ${PROJECT_SOURCE_DIR}/addon/shapeblend/samples.py
  COMMENT "Writing the sample plane pair and the spherical scaling pairs as OBJ files"
  VERBATIM)
add_custom_target(shapeblend_bench_samples ALL DEPENDS ${_samples})

foreach(bench bench_vertex_blend bench_analysis bench_recombine bench_spherical bench_smooth bench_correspondence)
  add_executable(${bench} ${bench}.cpp)
  target_link_libraries(${bench} PRIVATE shapeblend_engine shapeblend_warnings benchmark::benchmark_main)
  target_compile_definitions(${bench} PRIVATE
    SHAPEBLEND_BENCH_SAMPLES_DIR="${_samples_dir}"
    SHAPEBLEND_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(${bench} shapeblend_bench_samples)
endforeach()
