dgrl_library(envs)
target_link_libraries(dgrl_envs PUBLIC dgrl::core PRIVATE mujoco::mujoco)
target_compile_definitions(dgrl_envs PRIVATE DGRL_MAZE_DIR="${PROJECT_SOURCE_DIR}/configs/mazes")
