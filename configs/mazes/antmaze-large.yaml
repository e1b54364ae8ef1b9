# OGBench's large maze (antmaze-large) at OGBench's maze unit 4: the layout of pointmaze-large.
# The first grid line is row 0, the LOWEST y, matching OGBench's maze_map whose row index i maps
# to y. With origin_cell [1, 1] the centre of cell (i, j) is (4j - 4, 4i - 4), as OGBench's
# ij_to_xy. S marks OGBench's first task start (1, 1). G marks the goal cells of OGBench's five
# evaluation tasks (row, col): (1,1)->(7,10), (5,4)->(7,1), (7,4)->(1,10), (3,8)->(5,4),
# (1,1)->(5,4). The task list lives in envs/ant_tasks.cpp.
# Wall height is not in the source task; 2 m is this project's choice (the ant cannot climb it).
name: antmaze-large
cell_size: 4.0
wall_height: 2.0
origin_cell: [1, 1]
grid: |
  ############
  #S...#....G#
  #.##.#.#.#.#
  #......#...#
  #.####.###.#
  #..#G#.....#
  ##.#.#.#.###
  #G.#...#..G#
  ############
