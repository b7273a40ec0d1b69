cmake_minimum_required(VERSION 3.25)
project(chimera VERSION 0.1.0 LANGUAGES CXX)

# SPDX-License-Identifier: GPL-3.0-or-later
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
# CGAL code is 10-450x slower unoptimized, so even "Debug" tests would crawl: keep -O2 everywhere.
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG")

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

# ON or a -fsanitize list, e.g. -DCHIMERA_SANITIZE=address,undefined (scripts/sanitize).
set(CHIMERA_SANITIZE OFF CACHE STRING "Sanitizers to build with: OFF, ON (= address,undefined) or a -fsanitize list")
if(CHIMERA_SANITIZE)
  set(_san ${CHIMERA_SANITIZE})
  if(_san MATCHES "^(ON|on|On|TRUE|true|1|YES|yes)$")
    set(_san address,undefined)
  endif()
  add_compile_options(-fsanitize=${_san} -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=${_san})
  # -O2 kept: with clang and ASan, -O1 compiled the heaviest CGAL unit (alpha_wrap_cgal.cpp) in
  # 488 s against 498 s at -O2 (the front end dominates), and -O2 runs the tests faster.
  # Line tables only: file:line in every report at a fraction of -g's cost.
  add_compile_options($<IF:$<CXX_COMPILER_ID:Clang>,-gline-tables-only,-g1>)
  # The sanitizers' checks make Eigen's small expression functions (plain `inline`) too big for the
  # inliner: uninlined, point_mesh_distance's loop ran 14x slower under ASan+UBSan than in the
  # release build (3.99 s against 0.28 s); forced inline, 0.31 s. The checks stay: ASan instruments
  # after inlining and UBSan's are in each function's code before it (docs/HARDENING.md).
  add_compile_definitions("EIGEN_STRONG_INLINE=__attribute__((always_inline)) inline")
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(CGAL 5.5 REQUIRED)
include(CGAL_Eigen3_support)
find_package(nlohmann_json REQUIRED)
find_package(assimp 5.2 REQUIRED)
find_package(TBB REQUIRED)
find_package(CLI11 REQUIRED)
# libzip's CMake config wants the zipcmp tools installed; pkg-config needs only the -dev package.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)
find_package(ZLIB REQUIRED)
find_package(GTest REQUIRED)
find_package(embree 3.13 REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(OpenSSL REQUIRED)
# Evolve thumbnails: off-screen software GL and PNG encoding.
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(LIBPNG REQUIRED IMPORTED_TARGET libpng)

# One library, its sources grouped by pipeline stage: src/chimera/<stage>/*.cpp.
file(GLOB_RECURSE CHIMERA_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/chimera/*.cpp)
# Every CGAL call is in a *_cgal.cpp unit (the guide: heavy template libraries in few translation
# units). They are their own static library, chimera_cgal: about half of a cold build's CPU time is
# these six files. A sanitized build may link the release build's copy instead of compiling them
# again (CHIMERA_CGAL_LIBRARY, set by scripts/sanitize): CGAL's own code then runs uninstrumented,
# every other unit of ours is sanitized (docs/HARDENING.md, "session 7: the cold .ci/run cut").
set(CGAL_SOURCES ${CHIMERA_SOURCES})
list(FILTER CGAL_SOURCES INCLUDE REGEX "_cgal\\.cpp$")
list(FILTER CHIMERA_SOURCES EXCLUDE REGEX "_cgal\\.cpp$")
set(CHIMERA_CGAL_LIBRARY "" CACHE FILEPATH
    "A release build's libchimera_cgal.a to link instead of compiling src/chimera/*_cgal.cpp (scripts/sanitize)")
if(CHIMERA_CGAL_LIBRARY)
  add_library(chimera_cgal STATIC IMPORTED)
  set_target_properties(chimera_cgal PROPERTIES IMPORTED_LOCATION ${CHIMERA_CGAL_LIBRARY})
  set_property(TARGET chimera_cgal PROPERTY IMPORTED_LINK_INTERFACE_MULTIPLICITY 2)
else()
  add_library(chimera_cgal STATIC ${CGAL_SOURCES})
  target_include_directories(chimera_cgal PRIVATE ${CMAKE_SOURCE_DIR}/src)
  target_compile_options(chimera_cgal PRIVATE -Wall -Wextra -Wno-unused-parameter)
  target_link_libraries(chimera_cgal PRIVATE Eigen3::Eigen CGAL::CGAL CGAL::Eigen3_support)
  set_property(TARGET chimera_cgal PROPERTY LINK_INTERFACE_MULTIPLICITY 2)
  # Building the archive needs none of chimera_lib's objects (scripts/sanitize builds this alone).
  set_property(TARGET chimera_cgal PROPERTY OPTIMIZE_DEPENDENCIES ON)
endif()
add_library(chimera_lib STATIC ${CHIMERA_SOURCES})
set_target_properties(chimera_lib PROPERTIES OUTPUT_NAME chimera)
target_include_directories(chimera_lib PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_compile_options(chimera_lib PRIVATE -Wall -Wextra -Wno-unused-parameter)
target_link_libraries(chimera_lib
  PUBLIC Eigen3::Eigen
  PRIVATE chimera_cgal CGAL::CGAL CGAL::Eigen3_support nlohmann_json::nlohmann_json assimp::assimp TBB::tbb PkgConfig::LIBZIP ZLIB::ZLIB SQLite::SQLite3 OpenSSL::Crypto embree PkgConfig::OSMESA PkgConfig::LIBPNG)
# Two of the CGAL units call core functions (bounding_box, signed_volume, analyze_topology): the
# two static libraries depend on each other, and the linker sees each twice.
if(CHIMERA_CGAL_LIBRARY)
  set_property(TARGET chimera_cgal PROPERTY INTERFACE_LINK_LIBRARIES chimera_lib CGAL::CGAL CGAL::Eigen3_support)
else()
  target_link_libraries(chimera_cgal PRIVATE chimera_lib)
endif()

# The command-line program.
file(GLOB APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/app/*.cpp ${CMAKE_SOURCE_DIR}/app/server/*.cpp)
add_executable(chimera ${APP_SOURCES})
target_compile_options(chimera PRIVATE -Wall -Wextra -Wno-unused-parameter)
target_link_libraries(chimera PRIVATE chimera_lib CLI11::CLI11 nlohmann_json::nlohmann_json)
# three.js for the evolve gallery's 3D view, copied next to the gallery at write time (no CDN): the
# studio's pinned copy (web/package-lock.json), not the test harness's.
target_compile_definitions(chimera PRIVATE CHIMERA_THREE_DIR="${CMAKE_SOURCE_DIR}/web/node_modules/three")
# The studio (chimera serve): Debian builds cpp-httplib as a library; its flags must match the build's.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
target_link_libraries(chimera PRIVATE PkgConfig::HTTPLIB)
target_compile_definitions(chimera PRIVATE CHIMERA_WEB_DIR="${CMAKE_SOURCE_DIR}/web")
target_compile_definitions(chimera PRIVATE CHIMERA_DATA_DIR="${CMAKE_SOURCE_DIR}/data")  # studio's bundled BVHs

enable_testing()
add_subdirectory(tests)

option(CHIMERA_BENCH "Build benchmarks" ON)
if(CHIMERA_BENCH)
  add_subdirectory(bench)
endif()

option(CHIMERA_FUZZ "Build the libFuzzer targets in fuzz/ (clang only; scripts/fuzz)" OFF)
if(CHIMERA_FUZZ)
  add_subdirectory(fuzz)
endif()
