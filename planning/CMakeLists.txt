dgrl_library(planning)
target_link_libraries(dgrl_planning PUBLIC dgrl::core dgrl::graph PRIVATE fcl octomap ompl_iface nlohmann_json::nlohmann_json)
