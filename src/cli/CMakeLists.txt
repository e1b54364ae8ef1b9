if(NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
  return()
endif()
file(GLOB _cli_src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(dgrl ${_cli_src})
target_link_libraries(dgrl PRIVATE dgrl::agent dgrl::viz dgrl::tuning dgrl_torch CLI11::CLI11
                      nlohmann_json::nlohmann_json ${DGRL_YAML} mujoco::mujoco)
dgrl_warnings(dgrl)
