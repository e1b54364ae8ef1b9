# dgrl_library(NAME SOURCES a.cpp b.cpp ...): one static library per folder, aliased dgrl::NAME,
# built from the sources listed (relative to the folder), with the project's warning flags.
# Include paths are rooted at the repository (and src/), so includes read "graph/search.h",
# "core/rng.h", "agent/trainer.h".
function(dgrl_warnings tgt)
  target_compile_options(${tgt} PRIVATE -Wall -Wextra)
  if(DGRL_WERROR)
    target_compile_options(${tgt} PRIVATE -Werror)
  endif()
endfunction()

function(dgrl_library name)
  cmake_parse_arguments(PARSE_ARGV 1 _arg "" "" "SOURCES")
  if(_arg_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "dgrl_library(${name}): unknown arguments ${_arg_UNPARSED_ARGUMENTS}")
  endif()
  if(NOT _arg_SOURCES)
    message(FATAL_ERROR "dgrl_library(${name}): list the folder's sources after SOURCES")
  endif()
  add_library(dgrl_${name} STATIC ${_arg_SOURCES})
  add_library(dgrl::${name} ALIAS dgrl_${name})
  target_include_directories(dgrl_${name} PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
  set_target_properties(dgrl_${name} PROPERTIES LINKER_LANGUAGE CXX)
  dgrl_warnings(dgrl_${name})
endfunction()
