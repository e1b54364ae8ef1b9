# HRAC's U-maze for the point agent. The first grid line is row 0, the LOWEST y, so the picture
# is upside down compared with a plot: S (row 1) is at y = 0 and G (row 3) at y = 8.
# The origin defaults to the S cell, so the start is (0, 0) and the goal cell's centre (0, 8).
name: pointmaze-u
cell_size: 4.0
wall_height: 1.0
grid: |
  #####
  #S..#
  ###.#
  #G..#
  #####
