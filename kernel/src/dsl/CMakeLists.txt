# The world DSL: ANTLR4-generated lexer/parser (from grammar/SemapWorld.g4)
# plus the AST, checks and loader. The generated code and the parse tree stay
# inside this object library.
#
# Debian ships the ANTLR tool 4.7.2 and the C++ runtime 4.9; the packaged
# antlr4_generate() helper does not work with them, so the tool is called here.
find_program(SEMAP_ANTLR4_TOOL NAMES antlr4 REQUIRED)
find_path(SEMAP_ANTLR4_INCLUDE antlr4-runtime.h PATH_SUFFIXES antlr4-runtime REQUIRED)

if(NOT TARGET antlr4_shared_runtime)
  find_package(antlr4-runtime QUIET)
endif()
if(NOT TARGET antlr4_shared_runtime)
  find_library(SEMAP_ANTLR4_LIBRARY NAMES antlr4-runtime REQUIRED)
  add_library(antlr4_shared_runtime SHARED IMPORTED GLOBAL)
  set_target_properties(antlr4_shared_runtime PROPERTIES IMPORTED_LOCATION ${SEMAP_ANTLR4_LIBRARY})
endif()

set(grammar ${PROJECT_SOURCE_DIR}/grammar/SemapWorld.g4)
set(gen_dir ${CMAKE_CURRENT_BINARY_DIR}/antlr)
set(gen_sources
  ${gen_dir}/SemapWorldLexer.cpp ${gen_dir}/SemapWorldParser.cpp
  ${gen_dir}/SemapWorldVisitor.cpp ${gen_dir}/SemapWorldBaseVisitor.cpp)
set(gen_headers
  ${gen_dir}/SemapWorldLexer.h ${gen_dir}/SemapWorldParser.h
  ${gen_dir}/SemapWorldVisitor.h ${gen_dir}/SemapWorldBaseVisitor.h)
add_custom_command(
  OUTPUT ${gen_sources} ${gen_headers}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${gen_dir}
  COMMAND ${SEMAP_ANTLR4_TOOL} -Dlanguage=Cpp -no-listener -visitor -o ${gen_dir} -package semap_dsl_gen ${grammar}
  DEPENDS ${grammar}
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
  COMMENT "ANTLR4: generating the world DSL parser"
  VERBATIM)

file(GLOB dsl_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(semap_dsl_obj OBJECT ${dsl_sources} ${gen_sources})
# generated code is not ours to keep warning-free
set_source_files_properties(${gen_sources} PROPERTIES COMPILE_OPTIONS "-w")
target_include_directories(semap_dsl_obj SYSTEM PRIVATE ${SEMAP_ANTLR4_INCLUDE} ${gen_dir})
target_include_directories(semap_dsl_obj PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(semap_dsl_obj PRIVATE semap_kernel_deps semap_warnings)
