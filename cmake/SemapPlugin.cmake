# semap_add_plugin(<target> CATEGORY <solver|inference|partitioner> [NAME <name>] SOURCES ...)
#
# NAME (default: the target) is the plugin's name, as its SEMAP_EXPORT_PLUGIN
# says it, and its file's: libsemap-<name>.so. semap-manifest refuses a
# plugin whose descriptor gives another name or category.
#
# Declares a semap plugin: a shared library with hidden visibility that links
# the kernel, lands in the plugin folder of the build tree (or of an install),
# and carries a JSON manifest beside it so `semap plugins` can list it without
# loading it. Used by the plugins in this repository and, through the
# installed package config, by plugins built out of tree.
include_guard(GLOBAL)

function(semap_add_plugin target)
  cmake_parse_arguments(P "NO_INSTALL" "CATEGORY;NAME;OUTPUT_DIRECTORY" "SOURCES" ${ARGN})
  if(NOT P_CATEGORY)
    message(FATAL_ERROR "semap_add_plugin(${target}): CATEGORY is required")
  endif()
  if(NOT P_CATEGORY MATCHES "^(solver|inference|partitioner)$")
    message(FATAL_ERROR "semap_add_plugin(${target}): CATEGORY ${P_CATEGORY} is not one of solver, inference, "
                        "partitioner")
  endif()
  if(NOT P_NAME)
    set(P_NAME ${target})
  endif()
  add_library(${target} MODULE ${P_SOURCES})
  if(TARGET semap::kernel)
    target_link_libraries(${target} PRIVATE semap::kernel)
  else()
    target_link_libraries(${target} PRIVATE semap_kernel)
  endif()
  if(TARGET semap_warnings)
    target_link_libraries(${target} PRIVATE semap_warnings)
  endif()
  # unresolved symbols are build errors, not load-time refusals
  if(NOT SEMAP_SANITIZE)
    target_link_options(${target} PRIVATE -Wl,--no-undefined)
  endif()
  set_property(GLOBAL APPEND PROPERTY SEMAP_PLUGIN_TARGETS ${target})
  set_target_properties(${target} PROPERTIES
    PREFIX "libsemap-"
    OUTPUT_NAME ${P_NAME}
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON)
  if(P_OUTPUT_DIRECTORY)
    set(outdir ${P_OUTPUT_DIRECTORY})
  elseif(DEFINED SEMAP_PLUGIN_BUILD_DIR)
    set(outdir ${SEMAP_PLUGIN_BUILD_DIR})
  else()
    set(outdir ${CMAKE_CURRENT_BINARY_DIR}/plugins)
  endif()
  set_target_properties(${target} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${outdir})
  # The manifest is written after the build by the plugin itself being
  # described: `semap-manifest <plugin.so>` loads it once at build time and
  # writes <plugin>.json beside it, so the manifest can never disagree with
  # the descriptor.
  if(TARGET semap-manifest)
    set(manifest_tool $<TARGET_FILE:semap-manifest>)
  elseif(TARGET semap::manifest)
    set(manifest_tool $<TARGET_FILE:semap::manifest>)
  endif()
  if(manifest_tool)
    if(TARGET semap-manifest)
      add_dependencies(${target} semap-manifest)
    endif()
    add_custom_command(TARGET ${target} POST_BUILD
      COMMAND ${manifest_tool} $<TARGET_FILE:${target}> --category ${P_CATEGORY} --name ${P_NAME}
      COMMENT "Writing manifest of plugin ${P_NAME}")
  endif()
  if(NOT P_NO_INSTALL AND DEFINED SEMAP_PLUGIN_INSTALL_DIR)
    install(TARGETS ${target} LIBRARY DESTINATION ${SEMAP_PLUGIN_INSTALL_DIR})
    install(FILES ${outdir}/libsemap-${P_NAME}.json DESTINATION ${SEMAP_PLUGIN_INSTALL_DIR} OPTIONAL)
  endif()
endfunction()
