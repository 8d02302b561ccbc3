# One GoogleTest executable per folder tests/<area>/ (all its *.cpp), unless
# the folder has its own CMakeLists.txt. Tests run from the build tree and
# find plugins in ${SEMAP_PLUGIN_BUILD_DIR}.
find_package(GTest REQUIRED)
include(GoogleTest)

set(SEMAP_SHARED_DIR ${PROJECT_SOURCE_DIR}/../shared CACHE PATH "the shared/ folder with benchmarks and ProbLog programs")

# Broken-plugin fixtures (tests/fixtures/) are built here, outside every plugin folder.
set(SEMAP_FIXTURE_DIR ${PROJECT_BINARY_DIR}/test-fixtures)

function(semap_add_test_area area)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/*.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(semap_test_${area} ${sources})
  target_link_libraries(semap_test_${area} PRIVATE semap_kernel semap_warnings GTest::gtest GTest::gtest_main GTest::gmock)
  target_compile_definitions(semap_test_${area} PRIVATE
    SEMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    SEMAP_SHARED_DIR="${SEMAP_SHARED_DIR}"
    SEMAP_BINARY_DIR="${PROJECT_BINARY_DIR}"
    SEMAP_PLUGIN_DIR="${SEMAP_PLUGIN_BUILD_DIR}"
    SEMAP_FIXTURE_DIR="${SEMAP_FIXTURE_DIR}"
    SEMAP_MANIFEST_TOOL="$<TARGET_FILE:semap-manifest>"
    SEMAP_CLI="$<TARGET_FILE:semap>")
  # the CLI and the plugins must be built before tests that run them
  add_dependencies(semap_test_${area} semap semap-manifest)
  if(TARGET semap_all_plugins)
    add_dependencies(semap_test_${area} semap_all_plugins)
  endif()
  # PRE_TEST: the list is taken when ctest runs, so the conformance suites see
  # every plugin built by then, even one built after this test program.
  gtest_discover_tests(semap_test_${area} DISCOVERY_TIMEOUT 60 DISCOVERY_MODE PRE_TEST
    PROPERTIES ENVIRONMENT "SEMAP_PLUGIN_PATH=${SEMAP_PLUGIN_BUILD_DIR}" TIMEOUT 600)
endfunction()

# SEMAP_TEST_AREAS (a ;-list of folder names) builds only those test folders
# (plus fixtures); empty = all.
set(SEMAP_TEST_AREAS "" CACHE STRING "test folders to build (empty = all)")
file(GLOB test_areas LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${test_areas})
  get_filename_component(area ${dir} NAME)
  if(SEMAP_TEST_AREAS AND NOT area IN_LIST SEMAP_TEST_AREAS AND NOT area STREQUAL "fixtures")
    continue()
  endif()
  if(IS_DIRECTORY ${dir})
    if(EXISTS ${dir}/CMakeLists.txt)
      add_subdirectory(${dir})
    else()
      semap_add_test_area(${area})
    endif()
  endif()
endforeach()

# tests/plugin runs the conformance program on fixture folders
if(TARGET semap_test_plugin AND TARGET semap_test_conformance)
  target_compile_definitions(semap_test_plugin PRIVATE
    SEMAP_CONFORMANCE_PROGRAM="$<TARGET_FILE:semap_test_conformance>")
  add_dependencies(semap_test_plugin semap_test_conformance)
endif()

foreach(area plugin experiments)
  if(TARGET semap_test_${area} AND TARGET semap_fixtures)
    add_dependencies(semap_test_${area} semap_fixtures)
  endif()
endforeach()

# The conformance suites as an installed program, for plugins built out of
# tree (docs/plugin-guide.md): SEMAP_CONFORMANCE_DIR=<their plugin folder>
# semap-conformance. GoogleTest is linked statically (Debian's libgtest.a), so
# the installed program needs only libsemap.
if(TARGET semap_test_conformance)
  set_target_properties(semap_test_conformance PROPERTIES OUTPUT_NAME semap-conformance
    INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
  install(TARGETS semap_test_conformance RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
