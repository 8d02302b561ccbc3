# Tests of the inference backends. The backends' sources are compiled in as
# well, so their internals (BDD, variable orders) can be tested directly;
# plugin_test.cpp loads the built plugins through the kernel's loader.
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
set(exact_dir ${PROJECT_SOURCE_DIR}/plugins/inference-exact)
set(sampling_dir ${PROJECT_SOURCE_DIR}/plugins/inference-sampling)
add_executable(semap_test_inference ${sources}
  ${exact_dir}/exact_backend.cpp ${exact_dir}/mpe.cpp ${exact_dir}/bdd.cpp ${exact_dir}/variable_order.cpp
  ${exact_dir}/ddnnf.cpp ${exact_dir}/ddnnf_backend.cpp
  ${sampling_dir}/sampling_backend.cpp)
target_include_directories(semap_test_inference PRIVATE ${exact_dir} ${sampling_dir})
target_link_libraries(semap_test_inference PRIVATE semap_kernel semap_warnings GTest::gtest GTest::gtest_main GTest::gmock)
target_compile_definitions(semap_test_inference PRIVATE
  SEMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SEMAP_SHARED_DIR="${SEMAP_SHARED_DIR}"
  SEMAP_BINARY_DIR="${PROJECT_BINARY_DIR}"
  SEMAP_PLUGIN_DIR="${SEMAP_PLUGIN_BUILD_DIR}")
add_dependencies(semap_test_inference semap_inference_exact semap_inference_sampling)
gtest_discover_tests(semap_test_inference DISCOVERY_TIMEOUT 60
  PROPERTIES ENVIRONMENT "SEMAP_PLUGIN_PATH=${SEMAP_PLUGIN_BUILD_DIR}" TIMEOUT 600)
