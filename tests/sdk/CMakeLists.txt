# The installable SDK, end to end: install this build into a temporary
# prefix, build examples/plugin-sdk/ out of tree against it, and check that
# the installed `semap plugins` lists the example plugin and loads it.
if(SEMAP_SANITIZE)
  # the example would be built without the sanitizer runtime the kernel needs
  return()
endif()
add_test(NAME sdk.out_of_tree_plugin
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/out_of_tree.sh
    ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}/examples/plugin-sdk ${CMAKE_CURRENT_BINARY_DIR}/work
    ${CMAKE_COMMAND} ${CMAKE_MAKE_PROGRAM} ${CMAKE_GENERATOR} ${CMAKE_CXX_COMPILER})
set_tests_properties(sdk.out_of_tree_plugin PROPERTIES TIMEOUT 600 RUN_SERIAL ON)
