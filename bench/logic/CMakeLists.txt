# bench_logic: ProbLog2's benchmark programs through reader, grounder and the
# exact backend beside ProbLog2's times; generated grids/HMMs; variable orders;
# the sampler's speed. The backends' sources are compiled in for their stats.
set(exact_dir ${PROJECT_SOURCE_DIR}/plugins/inference-exact)
set(sampling_dir ${PROJECT_SOURCE_DIR}/plugins/inference-sampling)
add_executable(bench_logic ${CMAKE_CURRENT_SOURCE_DIR}/bench_logic.cpp
  ${exact_dir}/exact_backend.cpp ${exact_dir}/mpe.cpp ${exact_dir}/bdd.cpp ${exact_dir}/variable_order.cpp
  ${exact_dir}/ddnnf.cpp ${exact_dir}/ddnnf_backend.cpp
  ${sampling_dir}/sampling_backend.cpp)
target_include_directories(bench_logic PRIVATE ${exact_dir} ${sampling_dir} ${PROJECT_SOURCE_DIR}/tests/inference)
target_link_libraries(bench_logic PRIVATE semap_kernel semap_warnings CLI11::CLI11)
if(NOT DEFINED SEMAP_SHARED_DIR)
  set(SEMAP_SHARED_DIR ${PROJECT_SOURCE_DIR}/../shared)
endif()
target_compile_definitions(bench_logic PRIVATE SEMAP_SHARED_DIR="${SEMAP_SHARED_DIR}")
