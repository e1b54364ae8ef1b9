# planning/ must build without libtorch or MuJoCo (DGRL_BUILD_ENVS=OFF DGRL_BUILD_LEARNING=OFF).
dgrl_library(planning SOURCES geometry.cpp graph_planner.cpp motion_planner.cpp)
target_link_libraries(dgrl_planning PUBLIC dgrl::core dgrl::graph PRIVATE fcl octomap ompl_iface nlohmann_json::nlohmann_json)
