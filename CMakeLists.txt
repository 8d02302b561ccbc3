cmake_minimum_required(VERSION 3.18)
project(semap VERSION 0.1.0 LANGUAGES CXX)

# ---- options ---------------------------------------------------------------
option(SEMAP_BUILD_TESTS "Build the test suite" ON)
option(SEMAP_BUILD_BENCHMARKS "Build the benchmark programs under bench/" OFF)
option(SEMAP_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(SEMAP_WERROR "Treat warnings as errors (CI turns this on)" OFF)
option(SEMAP_LONG_TESTS "Register long-running tests (full benchmark corpora)" OFF)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)
# Where everything lands inside the build tree: one folder for libraries and
# plugins, one for programs, so the loader finds the build tree's plugins.
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(SEMAP_PLUGIN_BUILD_DIR ${PROJECT_BINARY_DIR}/lib/semap/plugins)
set(SEMAP_PLUGIN_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/semap/plugins)
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR};$ORIGIN/../..")
set(CMAKE_BUILD_RPATH_USE_ORIGIN ON)

# ---- warnings and sanitizers ------------------------------------------------
add_library(semap_warnings INTERFACE)
target_compile_options(semap_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow=local
  -Wnon-virtual-dtor -Woverloaded-virtual -Wno-unused-parameter)
if(SEMAP_WERROR)
  target_compile_options(semap_warnings INTERFACE -Werror)
endif()
if(SEMAP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  # GCC 12 under ASan reports maybe-uninitialized inside libstdc++'s <regex>
  # and <functional> (a known false positive of the sanitizer's
  # instrumentation); the ordinary build keeps the warning
  target_compile_options(semap_warnings INTERFACE -Wno-maybe-uninitialized)
endif()

# ---- floating point -----------------------------------------------------------
# No fused multiply-add contraction: a * b + c rounds twice, as written, on
# every CPU and under every -march, so a solve gives the same numbers to the
# bit on every machine, and the SIMD kernels' AVX2 and baseline clones agree
# (docs/solvers.md, "Shared point-based backup"). The baseline x86-64 target
# has no FMA, so this changes no result of the default build.
add_compile_options(-ffp-contract=off)

# ---- dependencies (all Debian packages, see scripts/bootstrap) --------------
find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED COMPONENTS filesystem)
find_package(TBB REQUIRED)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(SemapPlugin)

add_subdirectory(kernel)
add_subdirectory(plugins)

if(SEMAP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SEMAP_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

# ---- installable SDK ---------------------------------------------------------
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/semapConfig.cmake.in
  ${PROJECT_BINARY_DIR}/semapConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/semap)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/semapConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/semapConfig.cmake ${PROJECT_BINARY_DIR}/semapConfigVersion.cmake
  cmake/SemapPlugin.cmake DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/semap)
install(EXPORT semapTargets NAMESPACE semap:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/semap)
