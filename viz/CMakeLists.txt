# viz/ reads data (graphs, metrics) and writes pictures and logs; the CLI and the trainer (its
# TensorBoard writer) use it, and it depends on nothing but core and graph.
dgrl_library(viz)
target_link_libraries(dgrl_viz PUBLIC dgrl::core dgrl::graph nlohmann_json::nlohmann_json)
