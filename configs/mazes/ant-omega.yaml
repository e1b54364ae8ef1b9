# RIS's omega-shaped ant maze (multiworld AntFgMed*-v1): interior [-8, 8]^2 (16 x 16), walls
# x in [-3, 3], y in [-4, -2.5]; x in [-4.5, -3], y in [-4, 4]; x in [3, 4.5], y in [-4, 4];
# x in [-0.75, 0.75], y in [-8, -4]. The first grid line is row 0, the LOWEST y. 3.2 m cells put
# cell faces on +-8 (the ring of wall cells is the outer wall); the inner walls are extra walls.
# S and G mark the cells of RIS's test start box [-2.5, -2] x [-6.75, -6.25] and goal box
# [2, 2.5] x [-6.75, -6.25] (the boxes are in envs/ant_tasks.cpp).
# Wall height is not in the source task; 2 m is this project's choice (the ant cannot climb it).
name: ant-omega
cell_size: 3.2
wall_height: 2.0
origin_cell: [3, 3]
grid: |
  #######
  #.S.G.#
  #.....#
  #.....#
  #.....#
  #.....#
  #######
extra_walls:
  - [-3.0, -4.0, 3.0, -2.5]
  - [-4.5, -4.0, -3.0, 4.0]
  - [3.0, -4.0, 4.5, 4.0]
  - [-0.75, -8.0, 0.75, -4.0]
