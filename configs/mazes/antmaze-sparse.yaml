# HRAC's AntMazeSparse ('Maze2', maze_size_scaling 2, maze_height 0.5 -> 1 m walls). The first
# grid line is row 0, the LOWEST y. HRAC places the robot's origin at its first 'r' cell, (1, 1),
# so cell (i, j) is centred at (2j - 2, 2i - 2). HRAC's start cells are every free cell except
# (4, 1) and (5, 1); MazeSpec has one 'S', so the start list lives in the protocol
# (envs/ant_tasks.cpp). The goal (2, 9) lies on the face between free cell (5, 2) and wall cell
# (6, 2) of the centre corridor; it is not a cell centre, so no 'G' is marked.
name: antmaze-sparse
cell_size: 2.0
wall_height: 1.0
grid: |
  ##########
  #S.......#
  #........#
  #######..#
  #........#
  #........#
  #######..#
  #........#
  #........#
  ##########
