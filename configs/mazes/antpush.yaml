# HRAC's AntPush ('Push', maze_size_scaling 8, walls 4 m). The first grid line is row 0, the
# LOWEST y; the origin is the S cell (1, 2), so cell (i, j) is centred at (8j - 16, 8i - 8).
# Cell (2, 2), centre (0, 8), holds HRAC's movable block (Move.XY); MazeSpec has no symbol for it,
# so it is '.' here and the block is listed in the protocol (envs/ant_tasks.cpp). The goal
# (0, 19) lies in the G cell (3, 2), centre (0, 16).
name: antpush
cell_size: 8.0
wall_height: 4.0
grid: |
  #####
  #.S##
  #...#
  ##G##
  #####
