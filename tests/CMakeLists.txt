# One GoogleTest executable per stage folder (tests/<stage>/*.cpp), discovered into CTest.
include(GoogleTest)
set(CHIMERA_TEST_DATA ${CMAKE_SOURCE_DIR}/data)
set(CHIMERA_TEST_DIR ${CMAKE_SOURCE_DIR}/tests)
# ASan+UBSan builds (scripts/sanitize) run the suite several times slower.
# CHIMERA_TEST_SLOWDOWN scales the time limits the tests set themselves (the studio's job waits,
# the browser test's), so that a sanitized server that is slower is not taken for a stuck one.
set(CHIMERA_TEST_TIMEOUT 600)
set(CHIMERA_TEST_SLOWDOWN 1)
if(CHIMERA_SANITIZE)
  set(CHIMERA_TEST_TIMEOUT 1800)
  set(CHIMERA_TEST_SLOWDOWN 4)
endif()

option(CHIMERA_UNITY_TESTS "Compile the test files of a stage four to a translation unit" ON)

# `make test` builds this target (chimera and every test executable), not `all`: the benchmarks are
# built by `make bench` alone, which keeps them out of CI's time.
add_custom_target(chimera_tests)
add_dependencies(chimera_tests chimera)

file(GLOB STAGES LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(stage ${STAGES})
  if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${stage})
    file(GLOB stage_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${stage}/*.cpp)
    if(stage_sources)
      set(t test_${stage})
      add_executable(${t} ${stage_sources})
      # Unity build: each test file parses GoogleTest, Eigen and nlohmann-json again, which is most
      # of its compile time; four files to a unit (docs/HARDENING.md, "Unity builds of the tests").
      set_target_properties(${t} PROPERTIES UNITY_BUILD ${CHIMERA_UNITY_TESTS} UNITY_BUILD_BATCH_SIZE 4)
      target_link_libraries(${t} PRIVATE chimera_lib GTest::gtest_main nlohmann_json::nlohmann_json)
      target_compile_definitions(${t} PRIVATE
        CHIMERA_DATA_DIR="${CHIMERA_TEST_DATA}"
        CHIMERA_TEST_DIR="${CHIMERA_TEST_DIR}"
        CHIMERA_EXE="$<TARGET_FILE:chimera>"
        CHIMERA_TEST_SLOWDOWN=${CHIMERA_TEST_SLOWDOWN})
      add_dependencies(${t} chimera)
      add_dependencies(chimera_tests ${t})
      # tests/external judges our files with tools we did not write (Khronos validator, three.js,
      # Blender); the code that writes the files runs sanitized in the io and cli tests, so the
      # sanitized build leaves these to the release run (docs/HARDENING.md).
      if(CHIMERA_SANITIZE AND stage STREQUAL "external")
        set_target_properties(${t} PROPERTIES EXCLUDE_FROM_ALL ON)
      endif()
      gtest_discover_tests(${t} WORKING_DIRECTORY ${CMAKE_BINARY_DIR} DISCOVERY_TIMEOUT 60
        PROPERTIES TIMEOUT ${CHIMERA_TEST_TIMEOUT} LABELS ${stage})
    endif()
  endif()
endforeach()

# The command-line tests' files share file-local names (kExe, kData, Character): one unit each.
if(TARGET test_cli)
  set_target_properties(test_cli PROPERTIES UNITY_BUILD OFF)
endif()

# The studio's API tests talk HTTP through cpp-httplib's client (Debian builds it as a library).
if(TARGET test_studio)
  target_link_libraries(test_studio PRIVATE PkgConfig::HTTPLIB)
endif()

# The repository tests write to the index as an interrupted chimera or another program would.
if(TARGET test_repo)
  target_link_libraries(test_repo PRIVATE SQLite::SQLite3)
endif()
