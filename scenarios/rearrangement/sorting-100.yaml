# Sorting-100 (thesis 3.6.1): 4 colours of 25 blocks, each colour to its quadrant centre
# [+-30.25, +-30.25] within 30.25; packing factor 0.11 of the 121 x 121 in-bounds area.
name: sorting-100
description: Sort 100 blocks by colour into the four quadrants (thesis 3.6.1).
workspace:
  size: [125, 125]
  margin: 2
objects:
  - name: red
    color: red
    size: [4, 4]
    symmetry: 4
    count: 25
  - name: blue
    color: blue
    size: [4, 4]
    symmetry: 4
    count: 25
  - name: yellow
    color: yellow
    size: [4, 4]
    symmetry: 4
    count: 25
  - name: green
    color: green
    size: [4, 4]
    symmetry: 4
    count: 25
initial:
  kind: random
  seed: 0
pusher:
  size: [0.5, 3]
goals:
  - kind: euclidean
    object_class: red
    weights: [1, 1, 0]
    tolerance: 30.25
    goals:
      - [30.25, 30.25, 0]
  - kind: euclidean
    object_class: blue
    weights: [1, 1, 0]
    tolerance: 30.25
    goals:
      - [-30.25, 30.25, 0]
  - kind: euclidean
    object_class: yellow
    weights: [1, 1, 0]
    tolerance: 30.25
    goals:
      - [-30.25, -30.25, 0]
  - kind: euclidean
    object_class: green
    weights: [1, 1, 0]
    tolerance: 30.25
    goals:
      - [30.25, -30.25, 0]
planner:
  method: ils
  velocity_set: nesw
  greedy_distance: 50
  random_distance: 25
  greedy_probability: 0.75
  temperature: 1.7
  search_length: 10
  time_limit: 600
