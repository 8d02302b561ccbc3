# Perseus (Spaan & Vlassis 2005) as the solver plugin "perseus".
semap_add_plugin(semap_solver_perseus CATEGORY solver NAME perseus
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/perseus.cpp ${CMAKE_CURRENT_SOURCE_DIR}/plugin.cpp)
