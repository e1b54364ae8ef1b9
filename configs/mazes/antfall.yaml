# HRAC's AntFall ('Fall', maze_size_scaling 8, maze_height 0.5). The first grid line is row 0,
# the LOWEST y; the origin is the S cell (1, 1), so cell (i, j) is centred at (8j - 8, 8i - 8).
# MazeSpec cannot express HRAC's extra symbols, so these cells are '.' here and listed in the
# protocol (envs/ant_tasks.cpp): the movable block (Move.YZ) at cell (2, 2), centre (8, 8), and
# the chasm (-1) at cells (3, 1) and (3, 2), y in [12, 20]. The whole maze stands on a 4 m
# platform (0.5 * 8), except over the chasm. The goal (0, 27, 4.5) lies in the G cell (4, 1).
name: antfall
cell_size: 8.0
wall_height: 4.0
grid: |
  ####
  #S.#
  #..#
  #..#
  #G.#
  ####
