# One test executable per source folder (tests/<folder>/*_test.cpp, globbed: a new test file joins
# its folder's executable) so that torch is linked a few times, not once per file. Tests in
# *_slow_test.cpp files go in a second executable per folder labelled `slow`, which CI skips with
# `ctest -LE slow`.
find_package(GTest REQUIRED)
include(GoogleTest)

function(dgrl_test_folder folder)
  file(GLOB _fast CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*_test.cpp)
  file(GLOB _slow CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*_slow_test.cpp)
  if(_slow)
    list(REMOVE_ITEM _fast ${_slow})
  endif()
  string(REPLACE "/" "_" _name ${folder})
  foreach(kind fast slow)
    set(_files ${_${kind}})
    if(NOT _files)
      continue()
    endif()
    set(_exe ${_name}_tests)
    if(kind STREQUAL "slow")
      set(_exe ${_name}_slow_tests)
    endif()
    add_executable(${_exe} ${_files} ${CMAKE_CURRENT_SOURCE_DIR}/test_main.cpp)
    # test_main.cpp tunes the process as the dgrl executable does (tuning/)
    target_link_libraries(${_exe} PRIVATE ${ARGN} dgrl::core dgrl::tuning GTest::gtest)
    target_include_directories(${_exe} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_compile_definitions(${_exe} PRIVATE DGRL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                               DGRL_BINARY_DIR="${PROJECT_BINARY_DIR}")
    dgrl_warnings(${_exe})
    if(kind STREQUAL "slow")
      gtest_discover_tests(${_exe} PROPERTIES LABELS slow DISCOVERY_TIMEOUT 60)
    else()
      gtest_discover_tests(${_exe} DISCOVERY_TIMEOUT 60)
    endif()
  endforeach()
endfunction()

# Each folder's tests are built with its part (DGRL_BUILD_*): graph and planning need neither
# libtorch nor MuJoCo.
dgrl_test_folder(core dgrl::core)
dgrl_test_folder(tuning dgrl::tuning)
dgrl_test_folder(graph dgrl::graph)
dgrl_test_folder(planning dgrl::planning)
if(DGRL_BUILD_ENVS)
  dgrl_test_folder(envs dgrl::envs mujoco::mujoco)
endif()
if(DGRL_BUILD_LEARNING)
  dgrl_test_folder(learning dgrl::learning dgrl_torch)
endif()
if(DGRL_BUILD_VIZ)
  dgrl_test_folder(viz dgrl::viz)
endif()
if(DGRL_BUILD_AGENT)
  dgrl_test_folder(agent dgrl::agent dgrl::viz dgrl_torch)
  find_package(PNG REQUIRED)
  dgrl_test_folder(cli dgrl::core nlohmann_json::nlohmann_json PNG::PNG)
  add_dependencies(cli_tests dgrl)
endif()

# The Python module's tests (tests/python, unittest) with the interpreter it was built for
if(TARGET dgrl_python)
  add_test(NAME Python.Module
           COMMAND ${DGRL_PYTHON_EXECUTABLE} -m unittest discover -s ${CMAKE_CURRENT_SOURCE_DIR}/python -v)
  set_tests_properties(Python.Module PROPERTIES ENVIRONMENT
                       "PYTHONPATH=${PROJECT_BINARY_DIR}/python;OPENBLAS_NUM_THREADS=1;DGRL_EXE=$<TARGET_FILE:dgrl>;DGRL_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endif()
