# viz/ reads data (graphs, metrics) and writes pictures; nothing depends on it but the CLI.
dgrl_library(viz)
target_link_libraries(dgrl_viz PUBLIC dgrl::core dgrl::graph)
