# DHRL's AntMazeComplex (envs/antenv maze_env_utils.py, HIRO-style, maze_size_scaling 8, walls
# 0.5 * 8 = 4 m). The first grid line is row 0, the LOWEST y; the origin is the S cell (1, 1), so
# cell (i, j) is centred at (8j - 8, 8i - 8). G marks the cells of DHRL's four evaluation goals
# (40, 8), (16, 48), (40, 48), (16, 32) = cells (2, 6), (7, 3), (7, 6), (5, 3). DHRL's layout
# also has a 'g' label at cell (1, 6), centre (40, 0), which no evaluation goal uses; it is '.'.
name: antmaze-complex
cell_size: 8.0
wall_height: 4.0
grid: |
  #########
  #S..#...#
  ###.#.G.#
  #...##.##
  #.###..##
  #.#G#.###
  #.....#.#
  #.#G#.G.#
  #########
