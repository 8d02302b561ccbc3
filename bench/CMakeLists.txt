# Benchmark programs (SEMAP_BUILD_BENCHMARKS=ON). Every folder bench/<name>/
# with a CMakeLists.txt is added; benchmarks print tables with ratios against
# a baseline measured in the same run, and never assert on times.
file(GLOB bench_dirs LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${bench_dirs})
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
