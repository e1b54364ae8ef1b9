# core/: the ground floor, the vocabulary every part speaks (goal envs, mazes, config, errors,
# files, RNG, checkpoints). It includes no other part of dgrl.
dgrl_library(core SOURCES
  build_info.cpp
  checkpoint.cpp
  config.cpp
  error.cpp
  fs.cpp
  goal_env.cpp
  maze_spec.cpp
  rng.cpp
  xml.cpp)
target_link_libraries(dgrl_core PUBLIC Eigen3::Eigen PRIVATE ${DGRL_YAML} nlohmann_json::nlohmann_json)

# the commit the build comes from (core/build_info.h), refreshed on every build
set(_build_info ${CMAKE_CURRENT_BINARY_DIR}/build_info_generated.cpp)
add_custom_target(dgrl_build_info
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${_build_info}
          -DVERSION=${PROJECT_VERSION} -P ${PROJECT_SOURCE_DIR}/cmake/BuildInfo.cmake
  BYPRODUCTS ${_build_info}
  COMMENT "build info (git commit)")
target_sources(dgrl_core PRIVATE ${_build_info})
add_dependencies(dgrl_core dgrl_build_info)
