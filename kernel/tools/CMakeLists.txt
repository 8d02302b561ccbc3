# The `semap` program: one file per group of subcommands (cmd_<area>.cpp).
file(GLOB semap_cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/semap/*.cpp)
if(SEMAP_PARTIAL_KERNEL)
  # a kernel of some areas only (kernel/CMakeLists.txt): the plugin commands only
  set(semap_cli_sources ${CMAKE_CURRENT_SOURCE_DIR}/semap/main.cpp ${CMAKE_CURRENT_SOURCE_DIR}/semap/cmd_plugin.cpp)
endif()
add_executable(semap ${semap_cli_sources})
if(SEMAP_PARTIAL_KERNEL)
  target_compile_definitions(semap PRIVATE SEMAP_CLI_PLUGIN_COMMANDS_ONLY)
endif()
target_link_libraries(semap PRIVATE semap_kernel semap_warnings CLI11::CLI11 PkgConfig::TOMLPP)
set_target_properties(semap PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}" EXPORT_NAME cli)
install(TARGETS semap EXPORT semapTargets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# Writes the JSON manifest beside a plugin at build time (see SemapPlugin.cmake).
add_executable(semap-manifest manifest_main.cpp)
target_link_libraries(semap-manifest PRIVATE semap_kernel semap_warnings)
set_target_properties(semap-manifest PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}"
  EXPORT_NAME manifest)
add_executable(semap::manifest ALIAS semap-manifest)
install(TARGETS semap-manifest EXPORT semapTargets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
