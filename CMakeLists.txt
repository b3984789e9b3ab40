cmake_minimum_required(VERSION 3.24)
project(shapeblend VERSION 0.1.0 LANGUAGES CXX)

option(SHAPEBLEND_BUILD_PYTHON "Build the Python module shapeblend._core" ON)
option(SHAPEBLEND_BUILD_TESTS "Build the GoogleTest suite" OFF)
option(SHAPEBLEND_BUILD_BENCHMARKS "Build the Google Benchmark programs" OFF)
option(SHAPEBLEND_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SHAPEBLEND_WERROR "Treat warnings as errors" ON)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release)
endif()

# C++ libraries from Debian's -dev packages (nothing vendored).
if(POLICY CMP0167)
  cmake_policy(SET CMP0167 NEW)  # CGAL finds Boost through BoostConfig.cmake
  set(CMAKE_POLICY_DEFAULT_CMP0167 NEW)  # also inside CGAL's own config scope
endif()
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMesh REQUIRED CONFIG)  # before CGAL, whose FindOpenMesh.cmake would shadow the config
set(CGAL_DO_NOT_WARN_ABOUT_CMAKE_BUILD_TYPE TRUE)  # the sanitized test build is Debug on purpose
find_package(CGAL REQUIRED)

add_library(shapeblend_warnings INTERFACE)
target_compile_options(shapeblend_warnings INTERFACE -Wall -Wextra -Wpedantic $<$<BOOL:${SHAPEBLEND_WERROR}>:-Werror>)
if(SHAPEBLEND_SANITIZE)
  # -O1 (asserts stay on): CGAL and Eigen code at -O0 under ASan ran the tests 50-90x slower than Release
  # and compiled no faster; at -O1 ASan's usual 2-3x remains. -g1 (line tables: reports keep file:line)
  # builds about 2.5x faster than full debug info. GCC's maybe-uninitialized is unreliable with the
  # sanitizers (false positives in OpenMesh's VectorT here); the Release build keeps it as an error.
  add_compile_options(-O1 -g1 -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
                      -Wno-maybe-uninitialized)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(cpp)
if(SHAPEBLEND_BUILD_PYTHON)
  add_subdirectory(bindings)
endif()
if(SHAPEBLEND_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests/cpp)
endif()
if(SHAPEBLEND_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
