# bench_solvers: every solver plugin on every problem of shared/benchmarks/pomdp
# under one time budget, beside the reference values of VALUES.md, and the
# factored-IR speed-up on a generated room.
add_executable(bench_solvers ${CMAKE_CURRENT_SOURCE_DIR}/bench_solvers.cpp)
target_link_libraries(bench_solvers PRIVATE semap_kernel semap_warnings CLI11::CLI11)
target_include_directories(bench_solvers PRIVATE ${PROJECT_SOURCE_DIR}/tests/solvers)
if(NOT DEFINED SEMAP_SHARED_DIR)
  set(SEMAP_SHARED_DIR ${PROJECT_SOURCE_DIR}/../shared)
endif()
target_compile_definitions(bench_solvers PRIVATE
  SEMAP_SHARED_DIR="${SEMAP_SHARED_DIR}"
  SEMAP_PLUGIN_DIR="${SEMAP_PLUGIN_BUILD_DIR}")
if(TARGET semap_all_plugins)
  add_dependencies(bench_solvers semap_all_plugins)
endif()
