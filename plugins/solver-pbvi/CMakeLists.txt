# PBVI (Pineau, Gordon & Thrun 2003) as the solver plugin "pbvi".
semap_add_plugin(semap_solver_pbvi CATEGORY solver NAME pbvi
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/pbvi.cpp ${CMAKE_CURRENT_SOURCE_DIR}/plugin.cpp)
