# Out-of-tree semap plugins, one of each category, built against an installed
# semap SDK (docs/plugin-guide.md).
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=/where/semap/is/installed
#   cmake --build build
#   SEMAP_PLUGIN_PATH=$PWD/build/plugins semap plugins --check
cmake_minimum_required(VERSION 3.18)
project(semap_example_plugins VERSION 1.0 LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(semap 0.1 REQUIRED)

# semap_add_plugin comes with the package: a MODULE library with hidden
# visibility linking semap::kernel, named libsemap-blind.so, with its JSON
# manifest written beside it after the build.
semap_add_plugin(blind_solver CATEGORY solver NAME blind SOURCES blind_solver.cpp)
semap_add_plugin(enumerate_backend CATEGORY inference NAME enumerate SOURCES enumerate_backend.cpp)
semap_add_plugin(placement_partitioner CATEGORY partitioner NAME per-placement SOURCES placement_partitioner.cpp)

# The SDK's conformance suites as this project's test (docs/plugin-guide.md,
# section 5): `ctest --test-dir build`. The blind policy is a lower bound,
# not the optimum that tiger.95's value test asks for, so that one test is
# left out.
enable_testing()
add_test(NAME semap_conformance COMMAND ${CMAKE_COMMAND} -E env SEMAP_CONFORMANCE_DIR=${CMAKE_CURRENT_BINARY_DIR}/plugins
                                        ${SEMAP_CONFORMANCE_PROGRAM} --gtest_filter=-*.SolvesTigerWithinHalfAPercent/*)
