# Tests of the SARSOP plugin. Unit tests of its parts link the plugin's
# objects directly (semap_sarsop_core); the solver-level tests load the built
# plugin through the kernel's loader. sarsop_bench is a table-printing driver
# over the shared benchmark problems (not a test).
set(SEMAP_SARSOP_TEST_DEFS
  SEMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SEMAP_SHARED_DIR="${SEMAP_SHARED_DIR}"
  SEMAP_BINARY_DIR="${PROJECT_BINARY_DIR}"
  SEMAP_PLUGIN_DIR="${SEMAP_PLUGIN_BUILD_DIR}")

add_executable(semap_test_sarsop
  ${CMAKE_CURRENT_SOURCE_DIR}/sarsop_models.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/test_sarsop_bounds.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/test_sarsop_solve.cpp
  $<TARGET_OBJECTS:semap_sarsop_core>)
target_include_directories(semap_test_sarsop PRIVATE ${PROJECT_SOURCE_DIR}/plugins/solver-sarsop/src)
target_link_libraries(semap_test_sarsop PRIVATE semap_kernel semap_warnings GTest::gtest GTest::gtest_main GTest::gmock)
target_compile_definitions(semap_test_sarsop PRIVATE ${SEMAP_SARSOP_TEST_DEFS})
add_dependencies(semap_test_sarsop semap_solver_sarsop)
gtest_discover_tests(semap_test_sarsop DISCOVERY_TIMEOUT 60
  PROPERTIES ENVIRONMENT "SEMAP_PLUGIN_PATH=${SEMAP_PLUGIN_BUILD_DIR}" TIMEOUT 600)

add_executable(sarsop_bench ${CMAKE_CURRENT_SOURCE_DIR}/sarsop_bench.cpp ${CMAKE_CURRENT_SOURCE_DIR}/sarsop_models.cpp
  $<TARGET_OBJECTS:semap_sarsop_core>)
target_include_directories(sarsop_bench PRIVATE ${PROJECT_SOURCE_DIR}/plugins/solver-sarsop/src)
target_link_libraries(sarsop_bench PRIVATE semap_kernel semap_warnings)
target_compile_definitions(sarsop_bench PRIVATE ${SEMAP_SARSOP_TEST_DEFS})
