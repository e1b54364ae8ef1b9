# graph/ must build without libtorch, MuJoCo or OMPL.
dgrl_library(graph SOURCES goal_graph.cpp goal_graph_json.cpp search.cpp)
target_link_libraries(dgrl_graph PUBLIC dgrl::core PRIVATE nlohmann_json::nlohmann_json)
