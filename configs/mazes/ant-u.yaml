# RIS's U-shaped ant maze (multiworld AntULongTrain/TestEnv-v0): interior x in [-3.75, 3.75],
# y in [-9, 9] (7.5 x 18), central wall x in [-0.75, 0.75], y in [-6, 9] (the gap is at the
# bottom). The first grid line is row 0, the LOWEST y. MazeSpec centres a cell on the world
# origin, so no cell size puts cell faces on both +-3.75 and +-9: 1.5 m cells give the x faces,
# the ring of wall cells bounds x, and two 0.75 m extra walls close y at +-9. The central wall is
# an extra wall too. S and G mark the cells of RIS's test start box [-2.5, -2] x [7.25, 7.75]
# and goal box [2, 2.5] x [7.25, 7.75]; the boxes themselves are in envs/ant_tasks.cpp.
# Wall height is not in the source task; 2 m is this project's choice (the ant cannot climb it).
name: ant-u
cell_size: 1.5
wall_height: 2.0
origin_cell: [7, 3]
grid: |
  #######
  #.....#
  #.....#
  #.....#
  #.....#
  #.....#
  #.....#
  #.....#
  #.....#
  #.....#
  #.....#
  #.....#
  #S...G#
  #.....#
  #######
extra_walls:
  - [-3.75, 9.0, 3.75, 9.75]
  - [-3.75, -9.75, 3.75, -9.0]
  - [-0.75, -6.0, 0.75, 9.0]
