# Every folder plugins/<category>-<name>/ with a CMakeLists.txt is one plugin.
# SEMAP_PLUGINS (a ;-list of folder names, e.g. "solver-sarsop;inference-exact")
# builds only those; empty = all.
set(SEMAP_PLUGINS "" CACHE STRING "plugin folders to build (empty = all)")
file(GLOB plugin_dirs LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${plugin_dirs})
  get_filename_component(plugin_folder ${dir} NAME)
  if(SEMAP_PLUGINS AND NOT plugin_folder IN_LIST SEMAP_PLUGINS)
    continue()
  endif()
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

# semap_all_plugins: every plugin declared with semap_add_plugin, so tests
# (and `semap plugins`) can depend on all of them being built.
get_property(semap_plugin_targets GLOBAL PROPERTY SEMAP_PLUGIN_TARGETS)
add_custom_target(semap_all_plugins)
if(semap_plugin_targets)
  add_dependencies(semap_all_plugins ${semap_plugin_targets})
endif()
