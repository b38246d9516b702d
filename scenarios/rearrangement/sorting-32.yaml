# Sorting-32 (thesis 3.6.3), metres: 4 colours of 8 blocks of 25.4 mm in the
# 420 x 310 mm workspace (20 mm out-of-bounds band), each colour to its goal
# [+-95 mm, -495 mm +-67.5 mm] within 60 mm; 19.05 mm fence (its 3 mm depth is
# not in the thesis). 'Adversarially packed' start: the 32 blocks in a shuffled
# 8 x 4 grid at 26 mm pitch in the middle. Packing factor 0.20.
name: sorting-32
description: Sort 32 blocks by colour, the physical problem (thesis 3.6.3).
workspace:
  center: [0, -0.495]
  size: [0.42, 0.31]
  margin: 0.02
objects:
  - name: red
    color: red
    size: [0.0254, 0.0254]
    symmetry: 4
    count: 8
  - name: blue
    color: blue
    size: [0.0254, 0.0254]
    symmetry: 4
    count: 8
  - name: yellow
    color: yellow
    size: [0.0254, 0.0254]
    symmetry: 4
    count: 8
  - name: green
    color: green
    size: [0.0254, 0.0254]
    symmetry: 4
    count: 8
initial:
  kind: grid
  seed: 0
  columns: 8
  pitch: 0.026
pusher:
  size: [0.003, 0.01905]
goals:
  - kind: euclidean
    object_class: red
    weights: [1, 1, 0]
    tolerance: 0.06
    goals:
      - [0.095, -0.4275, 0]
  - kind: euclidean
    object_class: blue
    weights: [1, 1, 0]
    tolerance: 0.06
    goals:
      - [-0.095, -0.4275, 0]
  - kind: euclidean
    object_class: yellow
    weights: [1, 1, 0]
    tolerance: 0.06
    goals:
      - [-0.095, -0.5625, 0]
  - kind: euclidean
    object_class: green
    weights: [1, 1, 0]
    tolerance: 0.06
    goals:
      - [0.095, -0.5625, 0]
planner:
  method: egreedy
  velocity_set: nesw
  greedy_distance: 0.1
  random_distance: 0.05
  greedy_probability: 0.75
  temperature: 1.7
  search_length: 10
  time_limit: 1800
