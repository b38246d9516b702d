# Sorting-24 (thesis 3.6.1): 4 colours of 6 blocks, each colour to its quadrant centre
# [+-9, +-9] within 9; packing factor 0.30 of the 36 x 36 in-bounds area.
name: sorting-24
description: Sort 24 blocks by colour into the four quadrants (thesis 3.6.1).
workspace:
  size: [40, 40]
  margin: 2
objects:
  - name: red
    color: red
    size: [4, 4]
    symmetry: 4
    count: 6
  - name: blue
    color: blue
    size: [4, 4]
    symmetry: 4
    count: 6
  - name: yellow
    color: yellow
    size: [4, 4]
    symmetry: 4
    count: 6
  - name: green
    color: green
    size: [4, 4]
    symmetry: 4
    count: 6
initial:
  kind: random
  seed: 0
pusher:
  size: [0.5, 3]
goals:
  - kind: euclidean
    object_class: red
    weights: [1, 1, 0]
    tolerance: 9
    goals:
      - [9, 9, 0]
  - kind: euclidean
    object_class: blue
    weights: [1, 1, 0]
    tolerance: 9
    goals:
      - [-9, 9, 0]
  - kind: euclidean
    object_class: yellow
    weights: [1, 1, 0]
    tolerance: 9
    goals:
      - [-9, -9, 0]
  - kind: euclidean
    object_class: green
    weights: [1, 1, 0]
    tolerance: 9
    goals:
      - [9, -9, 0]
planner:
  method: ils
  velocity_set: nesw
  greedy_distance: 20
  random_distance: 4
  greedy_probability: 0.85
  temperature: 1.7
  search_length: 10
  time_limit: 30
