# Every external dependency in one place, with the Debian 12 packaging quirks handled
# (see docs/ARCHITECTURE.md and scripts/install-deps.sh). Only the parts that are built
# (DGRL_BUILD_*) look for theirs: graph/ and planning/ alone need neither MuJoCo nor libtorch.

# core, graph, planning: always
find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.2 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(fcl 0.7 REQUIRED)  # target `fcl` (no namespace); pulls ccd and octomap
find_package(octomap REQUIRED)  # target `octomap`
find_package(ompl REQUIRED)     # variables only (OMPL_INCLUDE_DIRS, OMPL_LIBRARIES)

# OMPL 1.5 exports no target; wrap its variables. Its OMPL_LIBRARIES names the boost
# serialization/filesystem/system .so files, which is why install-deps installs their -dev packages.
add_library(ompl_iface INTERFACE)
target_include_directories(ompl_iface SYSTEM INTERFACE ${OMPL_INCLUDE_DIRS})
target_link_libraries(ompl_iface INTERFACE ${OMPL_LIBRARIES})

# yaml-cpp 0.7 on Debian exports `yaml-cpp` (no namespace).
if(TARGET yaml-cpp::yaml-cpp)
  set(DGRL_YAML yaml-cpp::yaml-cpp)
else()
  set(DGRL_YAML yaml-cpp)
endif()

if(DGRL_BUILD_ENVS)
  find_package(mujoco REQUIRED)
  # MuJoCo's exported target names /usr/include/libqhull_r/ as an include dir; drop it so the
  # generate step does not depend on libqhull-dev being present.
  get_target_property(_mj_inc mujoco::mujoco INTERFACE_INCLUDE_DIRECTORIES)
  if(_mj_inc)
    list(FILTER _mj_inc EXCLUDE REGEX "libqhull_r")
    set_target_properties(mujoco::mujoco PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_mj_inc}")
  endif()
endif()

if(DGRL_BUILD_LEARNING)
  find_package(Torch REQUIRED)
  # libtorch's exported targets carry flags we do not want on every target; wrap them.
  add_library(dgrl_torch INTERFACE)
  target_link_libraries(dgrl_torch INTERFACE ${TORCH_LIBRARIES})
  target_compile_options(dgrl_torch INTERFACE ${TORCH_CXX_FLAGS})
endif()

if(DGRL_BUILD_AGENT)
  find_package(CLI11 REQUIRED)  # the dgrl CLI
endif()
