# The kernel: one shared library (libsemap.so) that the `semap` program and
# every plugin link. It is assembled from one OBJECT library per area so that
# an area can be compiled on its own (`--target semap_<area>_obj`).
set(SEMAP_ALL_AREAS core plugin pomdp logic world dsl compile coordinate sim)
# For working on one area while others are half-written: e.g.
# -DSEMAP_AREAS="core;plugin;pomdp;logic;world". Empty = all.
set(SEMAP_AREAS "" CACHE STRING "kernel areas to build (empty = all)")
set(SEMAP_PARTIAL_KERNEL OFF)
if(NOT SEMAP_AREAS)
  set(SEMAP_AREAS ${SEMAP_ALL_AREAS})
else()
  set(SEMAP_PARTIAL_KERNEL ON)
  message(STATUS "semap: partial kernel of areas ${SEMAP_AREAS} (the CLI gets only `semap plugins`)")
endif()

# Generated headers: version and build fingerprint.
set(SEMAP_GENERATED_INCLUDE ${CMAKE_CURRENT_BINARY_DIR}/include)
configure_file(src/core/version.hpp.in ${SEMAP_GENERATED_INCLUDE}/semap/core/version.hpp @ONLY)

add_library(semap_kernel_deps INTERFACE)
target_include_directories(semap_kernel_deps INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${SEMAP_GENERATED_INCLUDE}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_definitions(semap_kernel_deps INTERFACE BOOST_DLL_USE_STD_FS)
target_link_libraries(semap_kernel_deps INTERFACE
  Eigen3::Eigen TBB::tbb spdlog::spdlog fmt::fmt nlohmann_json::nlohmann_json
  Threads::Threads ${CMAKE_DL_LIBS})

set(SEMAP_KERNEL_OBJECTS)
foreach(area ${SEMAP_AREAS})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/${area}/CMakeLists.txt)
    # an area with generated code (dsl) describes itself
    add_subdirectory(src/${area})
  else()
    file(GLOB area_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/${area}/*.cpp)
    if(area_sources)
      add_library(semap_${area}_obj OBJECT ${area_sources})
      target_link_libraries(semap_${area}_obj PRIVATE semap_kernel_deps semap_warnings PkgConfig::TOMLPP)
    endif()
  endif()
  if(TARGET semap_${area}_obj)
    list(APPEND SEMAP_KERNEL_OBJECTS $<TARGET_OBJECTS:semap_${area}_obj>)
  endif()
endforeach()

if(TARGET semap_plugin_obj)
  # the install prefix's plugin folder, the last entry of the search path
  target_compile_definitions(semap_plugin_obj PRIVATE
    SEMAP_INSTALL_PLUGIN_DIR="${CMAKE_INSTALL_PREFIX}/${SEMAP_PLUGIN_INSTALL_DIR}")
endif()

add_library(semap_kernel SHARED ${SEMAP_KERNEL_OBJECTS})
add_library(semap::kernel ALIAS semap_kernel)
set_target_properties(semap_kernel PROPERTIES OUTPUT_NAME semap EXPORT_NAME kernel
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
target_link_libraries(semap_kernel PUBLIC semap_kernel_deps PRIVATE Boost::filesystem PkgConfig::TOMLPP)
# A symbol declared in a header but defined nowhere is a link error of
# libsemap, not a failure when a plugin is loaded.
if(NOT SEMAP_SANITIZE)
  target_link_options(semap_kernel PRIVATE -Wl,--no-undefined)
endif()
if(TARGET antlr4_shared_runtime)
  target_link_libraries(semap_kernel PRIVATE antlr4_shared_runtime)
endif()

set_target_properties(semap_kernel_deps PROPERTIES EXPORT_NAME kernel_deps)
install(TARGETS semap_kernel semap_kernel_deps EXPORT semapTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/semap DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY ${SEMAP_GENERATED_INCLUDE}/semap DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

add_subdirectory(tools)
