dgrl_library(agent)
target_link_libraries(dgrl_agent PUBLIC dgrl::core dgrl::graph dgrl::envs dgrl::learning
                      dgrl::planning PRIVATE dgrl::viz nlohmann_json::nlohmann_json ${DGRL_YAML})
