cell_size: 2
grid: |
  ####
  #S.#
  #.G#
  ####
extra_walls:
  - [0.1, 0.1, 0.5, 0.5]
