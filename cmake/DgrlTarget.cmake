# dgrl_library(NAME): one static library per folder, aliased dgrl::NAME, built from the folder's
# *.cpp files, with the project's warning flags. Include paths are rooted at the repository
# (and src/), so includes read "graph/search.h", "core/rng.h", "agent/trainer.h".
function(dgrl_warnings tgt)
  target_compile_options(${tgt} PRIVATE -Wall -Wextra)
  if(DGRL_WERROR)
    target_compile_options(${tgt} PRIVATE -Werror)
  endif()
endfunction()

function(dgrl_library name)
  file(GLOB _src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  if(NOT _src)
    # a folder whose sources are not written yet still configures
    file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/dgrl_${name}_empty.cpp "")
    set(_src ${CMAKE_CURRENT_BINARY_DIR}/dgrl_${name}_empty.cpp)
  endif()
  add_library(dgrl_${name} STATIC ${_src})
  add_library(dgrl::${name} ALIAS dgrl_${name})
  target_include_directories(dgrl_${name} PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
  set_target_properties(dgrl_${name} PROPERTIES LINKER_LANGUAGE CXX)
  dgrl_warnings(dgrl_${name})
endfunction()
