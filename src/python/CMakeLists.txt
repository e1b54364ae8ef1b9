# dgrl_python: the Python module _dgrl (module.cpp) and the package around it (dgrl/*.py), laid
# out as build/python/dgrl/ so that PYTHONPATH=build/python imports it. Built when pybind11 is
# found (Debian: pybind11-dev, installed by scripts/install-deps.sh); -DDGRL_BUILD_PYTHON=OFF skips it.
#
# The interpreter: Debian's /usr/bin/python3 unless -DPython_EXECUTABLE=... says otherwise. On
# machines with a pyenv or conda python first on PATH, FindPython would pick that one, whose numpy
# (if any) is not Debian's python3-numpy; the module would then build but not import.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python 3 COMPONENTS Interpreter Development.Module)
if(Python_FOUND)
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
if(NOT Python_FOUND OR NOT pybind11_FOUND)
  message(STATUS "dgrl: Python module off (needs python3-dev and pybind11-dev: "
                 "scripts/install-deps.sh installs them)")
  return()
endif()

set(_pkg ${PROJECT_BINARY_DIR}/python/dgrl)
# NO_EXTRAS: no LTO (it only lengthens the link of a module whose time is in MuJoCo)
pybind11_add_module(dgrl_python NO_EXTRAS module.cpp)
set_target_properties(dgrl_python PROPERTIES OUTPUT_NAME _dgrl LIBRARY_OUTPUT_DIRECTORY ${_pkg})
target_link_libraries(dgrl_python PRIVATE dgrl::agent dgrl::envs dgrl::core)
dgrl_warnings(dgrl_python)
# the pure-Python files next to the module; configure_file tracks each one, so an edit
# re-runs the configure step on the next build (a copy after linking would miss edits that
# relink nothing)
foreach(_name __init__.py spaces.py)
  configure_file(${CMAKE_CURRENT_SOURCE_DIR}/dgrl/${_name} ${_pkg}/${_name} COPYONLY)
endforeach()
set(DGRL_PYTHON_EXECUTABLE ${Python_EXECUTABLE} PARENT_SCOPE)
