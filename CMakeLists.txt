cmake_minimum_required(VERSION 3.16)
project(dgrl VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

option(DGRL_WERROR "Treat warnings in the project's own targets as errors" ON)
option(DGRL_BUILD_TESTS "Build the GoogleTest suite" ON)
option(DGRL_BUILD_BENCH "Build benchmarks under bench/" ON)
option(DGRL_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(DGRL_PYTHON "Build the Python module (src/python) when pybind11 is found" ON)
if(DGRL_SANITIZE OR DGRL_FUZZ)
  # a sanitized module imports only with the sanitizer runtime preloaded into python itself
  set(DGRL_PYTHON OFF)
endif()
if(DGRL_PYTHON)
  # The module is a shared object that links every library (the Agent class trains nothing but
  # loads runs), so they are compiled position-independent. -fno-semantic-interposition keeps
  # GCC inlining calls between a library's own global functions as it does without -fPIC.
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  add_compile_options($<$<COMPILE_LANG_AND_ID:CXX,GNU>:-fno-semantic-interposition>)
endif()
option(DGRL_FUZZ "Build the libFuzzer harnesses in bench/fuzz (needs clang; see scripts/fuzz.sh)"
       OFF)

if(DGRL_SANITIZE)
  # -fno-sanitize=vptr: libtorch is built without RTTI data the vptr check needs
  add_compile_options(-fsanitize=address,undefined -fno-sanitize=vptr -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

if(DGRL_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "DGRL_FUZZ needs clang (libFuzzer): configure with "
                        "-DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang")
  endif()
  # coverage instrumentation for every library the harnesses link
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
endif()

include(cmake/DgrlDeps.cmake)
include(cmake/DgrlTarget.cmake)

add_subdirectory(src/core)
add_subdirectory(graph)
add_subdirectory(envs)
add_subdirectory(learning)
add_subdirectory(planning)
add_subdirectory(viz)
add_subdirectory(src/agent)
add_subdirectory(src/cli)
if(DGRL_PYTHON)
  add_subdirectory(src/python)
endif()

if(DGRL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(DGRL_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(DGRL_FUZZ)
  add_subdirectory(bench/fuzz)
endif()
