# SPDX-License-Identifier: GPL-3.0-or-later
# One executable per bench/*.cpp, e.g. bench_bone_heat (Google Benchmark) or bench_autoweights
# (a plain main() for the side-by-side comparison with Blender; reads its skeleton JSON with nlohmann).
# bench/support/*.cpp (remeshing for bench_scaling; CGAL only in *_cgal.cpp) is a small library
# linked to every bench.
find_package(benchmark REQUIRED)
file(GLOB BENCH_SUPPORT CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp)
add_library(chimera_bench_support STATIC ${BENCH_SUPPORT})
target_link_libraries(chimera_bench_support PUBLIC chimera_lib PRIVATE CGAL::CGAL CGAL::Eigen3_support)
file(GLOB BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src ${BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE chimera_bench_support chimera_lib benchmark::benchmark nlohmann_json::nlohmann_json)
  target_compile_definitions(${name} PRIVATE CHIMERA_DATA_DIR="${CMAKE_SOURCE_DIR}/data")
endforeach()
# scripts/bench builds this and the chimera CLI only, not the test suite.
list(TRANSFORM BENCH_SOURCES REPLACE ".*/([^/]+)\\.cpp$" "\\1" OUTPUT_VARIABLE BENCH_TARGETS)
add_custom_target(chimera_benches DEPENDS ${BENCH_TARGETS})
