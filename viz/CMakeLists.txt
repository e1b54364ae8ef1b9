# viz/ reads data (graphs, metrics) and writes pictures and logs; the CLI and the trainer (its
# TensorBoard writer) use it, and it depends on nothing but core and graph.
dgrl_library(viz SOURCES
  graph_dot.cpp
  graph_export.cpp
  graph_svg.cpp
  plot.cpp
  report.cpp
  stats.cpp
  tensorboard.cpp)
target_link_libraries(dgrl_viz PUBLIC dgrl::core dgrl::graph nlohmann_json::nlohmann_json)
