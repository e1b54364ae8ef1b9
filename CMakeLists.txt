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

include(CMakeDependentOption)
include(FeatureSummary)

# The parts, floor by floor (docs/ARCHITECTURE.md): core/ and tuning/ are the ground; they, graph/
# and planning/ are always built (they need neither libtorch nor MuJoCo); every other part can be
# switched off. A part whose floors below are off is turned off with it, and says so.
option(DGRL_BUILD_ENVS "MuJoCo tasks, VecEnv and rendering (envs/; needs MuJoCo, EGL/OSMesa headers, libpng)" ON)
option(DGRL_BUILD_LEARNING "Learners: TD3, SAC, RIS, HRAC, the quantizer (learning/; needs libtorch)" ON)
option(DGRL_BUILD_VIZ "Plots, reports, graph export, TensorBoard writer (viz/)" ON)
cmake_dependent_option(DGRL_BUILD_AGENT
  "The agent and the dgrl CLI (src/agent, src/cli; need envs, learning and viz)" ON
  "DGRL_BUILD_ENVS;DGRL_BUILD_LEARNING;DGRL_BUILD_VIZ" OFF)
cmake_dependent_option(DGRL_BUILD_PYTHON
  "The Python module (src/python; needs the agent, and pybind11 to be found)" ON
  "DGRL_BUILD_AGENT" OFF)
option(DGRL_BUILD_TESTS "Build the GoogleTest suite of every part that is built" ON)
option(DGRL_BUILD_BENCH "Build bench/ (the benchmarks themselves are `dgrl bench` commands; bench/fuzz needs DGRL_FUZZ)" ON)
option(DGRL_WERROR "Treat warnings in the project's own targets as errors" ON)
option(DGRL_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(DGRL_FUZZ "Build the libFuzzer harnesses in bench/fuzz (needs clang; see scripts/fuzz.sh)"
       OFF)

# say so when a part is off only because one it needs is (not when it was asked off itself)
foreach(_part AGENT PYTHON)
  if(NOT DGRL_BUILD_${_part} AND (NOT DEFINED CACHE{DGRL_BUILD_${_part}}
                                  OR "$CACHE{DGRL_BUILD_${_part}}"))
    message(STATUS "dgrl: DGRL_BUILD_${_part} is off: a part it needs is off "
                   "(the agent needs envs, learning and viz; python needs the agent)")
  endif()
endforeach()
if(DGRL_FUZZ AND NOT DGRL_BUILD_BENCH)
  message(FATAL_ERROR "DGRL_FUZZ builds bench/fuzz: it needs DGRL_BUILD_BENCH=ON")
endif()
if(DGRL_SANITIZE OR DGRL_FUZZ)
  # a sanitized module imports only with the sanitizer runtime preloaded into python itself
  set(DGRL_BUILD_PYTHON OFF)
endif()

add_feature_info(DGRL_BUILD_ENVS DGRL_BUILD_ENVS "envs/: MuJoCo tasks, VecEnv, rendering")
add_feature_info(DGRL_BUILD_LEARNING DGRL_BUILD_LEARNING "learning/: the libtorch learners")
add_feature_info(DGRL_BUILD_VIZ DGRL_BUILD_VIZ "viz/: plots, reports, graph export, TensorBoard")
add_feature_info(DGRL_BUILD_AGENT DGRL_BUILD_AGENT "src/agent and the dgrl CLI (need envs, learning, viz)")
add_feature_info(DGRL_BUILD_PYTHON DGRL_BUILD_PYTHON "src/python: the Python module (needs the agent)")
add_feature_info(DGRL_BUILD_TESTS DGRL_BUILD_TESTS "tests/: the GoogleTest suite of the parts built")
add_feature_info(DGRL_BUILD_BENCH DGRL_BUILD_BENCH "bench/")
add_feature_info(DGRL_SANITIZE DGRL_SANITIZE "AddressSanitizer and UndefinedBehaviorSanitizer")
add_feature_info(DGRL_FUZZ DGRL_FUZZ "libFuzzer harnesses (bench/fuzz)")

if(DGRL_BUILD_PYTHON)
  # The module is a shared object that links every library (the Agent class trains nothing but
  # loads runs), so they are compiled position-independent. -fno-semantic-interposition keeps
  # GCC inlining calls between a library's own global functions as it does without -fPIC.
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  add_compile_options($<$<COMPILE_LANG_AND_ID:CXX,GNU>:-fno-semantic-interposition>)
endif()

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

# floor 1, the ground: vocabulary (core/) and process tuning (tuning/)
add_subdirectory(core)
add_subdirectory(tuning)
# floor 2: parts that know only the ground
add_subdirectory(graph)
if(DGRL_BUILD_LEARNING)
  add_subdirectory(learning)
endif()
if(DGRL_BUILD_ENVS)
  add_subdirectory(envs)
endif()
# floor 3: parts built on floor 2
add_subdirectory(planning)
if(DGRL_BUILD_VIZ)
  add_subdirectory(viz)
endif()
# floor 4, the agent, and floor 5, what a user runs
if(DGRL_BUILD_AGENT)
  add_subdirectory(src/agent)
  add_subdirectory(src/cli)
endif()
if(DGRL_BUILD_PYTHON)
  add_subdirectory(src/python)
endif()

if(DGRL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(DGRL_BUILD_BENCH)
  add_subdirectory(bench)
endif()

feature_summary(WHAT ENABLED_FEATURES DISABLED_FEATURES)
