dgrl_library(core)
target_link_libraries(dgrl_core PUBLIC Eigen3::Eigen PRIVATE ${DGRL_YAML} nlohmann_json::nlohmann_json)
