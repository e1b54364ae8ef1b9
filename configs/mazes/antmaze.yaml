# HRAC's AntMaze U-maze (maze_env_utils.py 'Maze', maze_size_scaling 8, maze_height 0.5): the
# same layout as pointmaze-u at 8 m cells. The first grid line is row 0, the LOWEST y. The origin
# defaults to the S cell, so the start is (0, 0); the G cell's centre (0, 16) is HRAC's
# evaluation goal. Walls are 0.5 * 8 = 4 m high, as HRAC's maze blocks.
name: antmaze
cell_size: 8.0
wall_height: 4.0
grid: |
  #####
  #S..#
  ###.#
  #G..#
  #####
