# RIS's S-shaped ant maze (multiworld AntFbMed*-v1): interior [-6, 6]^2 (12 x 12), walls
# x in [-3, -1.5], y in [-3, 6] (hanging from the top) and x in [1.5, 3], y in [-6, 3] (rising
# from the bottom). The first grid line is row 0, the LOWEST y. 4 m cells put cell faces on
# +-6 (the ring of wall cells is the outer wall); the two walls are extra walls. S and G mark the
# cells of RIS's test start box [-4.75, -4.25] x [4.25, 4.75] and goal box
# [4.25, 4.75] x [-4.75, -4.25] (the boxes are in envs/ant_tasks.cpp).
# Wall height is not in the source task; 2 m is this project's choice (the ant cannot climb it).
name: ant-s
cell_size: 4.0
wall_height: 2.0
origin_cell: [2, 2]
grid: |
  #####
  #..G#
  #...#
  #S..#
  #####
extra_walls:
  - [-3.0, -3.0, -1.5, 6.0]
  - [1.5, -6.0, 3.0, 3.0]
