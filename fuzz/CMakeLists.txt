# SPDX-License-Identifier: GPL-3.0-or-later
# libFuzzer targets for the importers and the studio API request parser (clang only).
# A separate small library from the core and io sources, instrumented for coverage and built with
# ASan+UBSan: the CGAL translation units are left out (nothing in io calls them, and they take
# minutes to compile), so a fuzz build is a couple of minutes on this machine.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "CHIMERA_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
endif()

file(GLOB FUZZ_LIB_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_SOURCE_DIR}/src/chimera/core/*.cpp ${CMAKE_SOURCE_DIR}/src/chimera/io/*.cpp)
list(FILTER FUZZ_LIB_SOURCES EXCLUDE REGEX "_cgal\\.cpp$")

set(FUZZ_SAN -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
add_library(chimera_fuzz_lib STATIC ${FUZZ_LIB_SOURCES})
target_include_directories(chimera_fuzz_lib PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_compile_options(chimera_fuzz_lib PRIVATE -Wall -Wextra -Wno-unused-parameter PUBLIC -g ${FUZZ_SAN} -fsanitize=fuzzer-no-link)
target_link_libraries(chimera_fuzz_lib
  PUBLIC Eigen3::Eigen
  PRIVATE nlohmann_json::nlohmann_json assimp::assimp PkgConfig::LIBZIP ZLIB::ZLIB OpenSSL::Crypto)

file(GLOB FUZZ_TARGETS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(src ${FUZZ_TARGETS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE chimera_fuzz_lib)
  target_link_options(${name} PRIVATE ${FUZZ_SAN} -fsanitize=fuzzer)
  list(APPEND CHIMERA_FUZZERS ${name})
endforeach()
add_custom_target(fuzzers DEPENDS ${CHIMERA_FUZZERS})

# The io and core unit tests against the same sanitized library: ASan+UBSan coverage of every
# reader in a few minutes, without the CGAL translation units a full -DCHIMERA_SANITIZE build
# compiles (tests that need CGAL, *self_intersection*, stay in scripts/sanitize).
find_package(GTest REQUIRED)
foreach(stage io core)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/${stage}/*.cpp)
  list(FILTER sources EXCLUDE REGEX "self_intersection")
  set(t test_${stage}_sanitized)
  add_executable(${t} ${sources})
  target_link_libraries(${t} PRIVATE chimera_fuzz_lib GTest::gtest_main nlohmann_json::nlohmann_json)
  target_link_options(${t} PRIVATE ${FUZZ_SAN})
  target_compile_definitions(${t} PRIVATE CHIMERA_DATA_DIR="${CMAKE_SOURCE_DIR}/data"
                             CHIMERA_TEST_DIR="${CMAKE_SOURCE_DIR}/tests")
endforeach()
