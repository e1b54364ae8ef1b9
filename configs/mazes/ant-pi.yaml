# RIS's Pi-shaped ant maze (multiworld AntMazeMed*-v1): interior [-8, 8]^2 (16 x 16), walls
# x in [0.75, 4], y in [2.5, 4]; x in [-4, -0.75], y in [2.5, 4]; x in [-0.75, 0.75], y in [-4, 8];
# x in [4, 8], y in [-3, -1.5]; x in [-8, -4], y in [-3, -1.5]. The first grid line is row 0, the
# LOWEST y. 3.2 m cells put cell faces on +-8 (the ring of wall cells is the outer wall); the
# inner walls are extra walls. S and G mark the cells of RIS's test start box
# [-2.5, -2] x [6.25, 6.75] and goal box [2, 2.5] x [6.25, 6.75], the two sides of the central
# wall (the boxes are in envs/ant_tasks.cpp).
# Wall height is not in the source task; 2 m is this project's choice (the ant cannot climb it).
name: ant-pi
cell_size: 3.2
wall_height: 2.0
origin_cell: [3, 3]
grid: |
  #######
  #.....#
  #.....#
  #.....#
  #.....#
  #.S.G.#
  #######
extra_walls:
  - [0.75, 2.5, 4.0, 4.0]
  - [-4.0, 2.5, -0.75, 4.0]
  - [-0.75, -4.0, 0.75, 8.0]
  - [4.0, -3.0, 8.0, -1.5]
  - [-8.0, -3.0, -4.0, -1.5]
