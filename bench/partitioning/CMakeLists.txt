# bench_partitioning: the paper's central claim in numbers: solve time and
# memory of one POMDP per room against one POMDP of the whole house, on the
# apartment and on generated houses of 4 to 16 rooms.
add_executable(bench_partitioning ${CMAKE_CURRENT_SOURCE_DIR}/bench_partitioning.cpp)
target_link_libraries(bench_partitioning PRIVATE semap_kernel semap_warnings CLI11::CLI11)
target_compile_definitions(bench_partitioning PRIVATE SEMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
