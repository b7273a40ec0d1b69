# SPDX-License-Identifier: GPL-3.0-or-later
# libFuzzer targets for the importers and the studio API request parser (clang only).
# With CHIMERA_SANITIZE (scripts/sanitize, CI) they link the sanitized chimera_lib of that build, so
# one library build serves the tests and the fuzzers. Alone (scripts/fuzz in build-fuzz) they use a
# small library from the core and io sources, instrumented and built with ASan+UBSan, without the
# CGAL translation units (nothing in io calls them, and they take minutes to compile).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "CHIMERA_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
endif()

file(GLOB FUZZ_LIB_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_SOURCE_DIR}/src/chimera/core/*.cpp ${CMAKE_SOURCE_DIR}/src/chimera/io/*.cpp)
list(FILTER FUZZ_LIB_SOURCES EXCLUDE REGEX "_cgal\\.cpp$")

set(FUZZ_SAN -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
if(CHIMERA_SANITIZE)
  # One build for the sanitized test suite and the fuzzers (scripts/sanitize, `make sanitize fuzz`,
  # CI): the fuzzers link the already sanitized chimera_lib, whose core and io sources also get the
  # coverage instrumentation libFuzzer steers by. The other stages stay uninstrumented: no fuzzer
  # reaches them, and the tests run them at plain ASan speed.
  set_source_files_properties(${FUZZ_LIB_SOURCES} DIRECTORY ${CMAKE_SOURCE_DIR}
                              PROPERTIES COMPILE_OPTIONS -fsanitize=fuzzer-no-link)
  set(CHIMERA_FUZZ_LIB chimera_lib)
else()
  add_library(chimera_fuzz_lib STATIC ${FUZZ_LIB_SOURCES})
  target_include_directories(chimera_fuzz_lib PUBLIC ${CMAKE_SOURCE_DIR}/src)
  target_compile_options(chimera_fuzz_lib PRIVATE -Wall -Wextra -Wno-unused-parameter PUBLIC -g ${FUZZ_SAN} -fsanitize=fuzzer-no-link)
  target_link_libraries(chimera_fuzz_lib
    PUBLIC Eigen3::Eigen
    PRIVATE nlohmann_json::nlohmann_json assimp::assimp PkgConfig::LIBZIP ZLIB::ZLIB OpenSSL::Crypto)
  set(CHIMERA_FUZZ_LIB chimera_fuzz_lib)
endif()

file(GLOB FUZZ_TARGETS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(src ${FUZZ_TARGETS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE ${CHIMERA_FUZZ_LIB})
  target_link_options(${name} PRIVATE ${FUZZ_SAN} -fsanitize=fuzzer)
  list(APPEND CHIMERA_FUZZERS ${name})
endforeach()
add_custom_target(fuzzers DEPENDS ${CHIMERA_FUZZERS})

# The io and core unit tests against the same sanitized library: ASan+UBSan coverage of every
# reader in a few minutes, without the CGAL translation units a full -DCHIMERA_SANITIZE build
# compiles (tests that need CGAL, *self_intersection*, stay in scripts/sanitize).
# (A CHIMERA_SANITIZE build already has the whole suite sanitized.)
if(NOT CHIMERA_SANITIZE)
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
endif()
