# SARSOP (Kurniawati, Hsu & Lee 2008) as the solver plugin "sarsop".
# The algorithm lives in an OBJECT library so the unit tests in tests/sarsop
# can test its parts (bounds, tree, sampling) directly; the plugin is the same
# objects plus the glue that exports the descriptor.
set(SEMAP_SARSOP_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/src/belief_tree.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/lower_bound.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/upper_bound.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/sampling.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/pruning.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/sarsop_engine.cpp)

add_library(semap_sarsop_core OBJECT ${SEMAP_SARSOP_SOURCES})
target_link_libraries(semap_sarsop_core PRIVATE semap_kernel_deps semap_warnings)
set_target_properties(semap_sarsop_core PROPERTIES
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON POSITION_INDEPENDENT_CODE ON)
target_include_directories(semap_sarsop_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)

semap_add_plugin(semap_solver_sarsop CATEGORY solver NAME sarsop
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/sarsop_solver.cpp $<TARGET_OBJECTS:semap_sarsop_core>)
target_include_directories(semap_solver_sarsop PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
