if(NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
  return()
endif()
add_executable(dgrl main.cpp)
target_link_libraries(dgrl PRIVATE dgrl::agent dgrl::viz dgrl_torch CLI11::CLI11
                      nlohmann_json::nlohmann_json)
dgrl_warnings(dgrl)
