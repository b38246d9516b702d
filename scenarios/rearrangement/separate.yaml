# Separate (thesis 3.6.1): 25 blocks to the 5 x 5 grid [15 - 7.5 i, 15 - 7.5 j] by
# linear assignment, within 0.1; the 0.5 x 0.5 pusher; packing factor 0.31.
name: separate
description: Separate 25 blocks into a 5 x 5 grid (thesis 3.6.1).
workspace:
  size: [40, 40]
  margin: 2
objects:
  - name: block
    color: gray
    size: [4, 4]
    symmetry: 4
    count: 25
initial:
  kind: random
  seed: 0
pusher:
  size: [0.5, 0.5]
goals:
  - kind: assignment
    object_class: block
    weights: [1, 1, 0]
    tolerance: 0.1
    goals:
      - [15, 15, 0]
      - [15, 7.5, 0]
      - [15, 0, 0]
      - [15, -7.5, 0]
      - [15, -15, 0]
      - [7.5, 15, 0]
      - [7.5, 7.5, 0]
      - [7.5, 0, 0]
      - [7.5, -7.5, 0]
      - [7.5, -15, 0]
      - [0, 15, 0]
      - [0, 7.5, 0]
      - [0, 0, 0]
      - [0, -7.5, 0]
      - [0, -15, 0]
      - [-7.5, 15, 0]
      - [-7.5, 7.5, 0]
      - [-7.5, 0, 0]
      - [-7.5, -7.5, 0]
      - [-7.5, -15, 0]
      - [-15, 15, 0]
      - [-15, 7.5, 0]
      - [-15, 0, 0]
      - [-15, -7.5, 0]
      - [-15, -15, 0]
planner:
  method: ils
  velocity_set: nesw
  greedy_distance: 20
  random_distance: 4
  greedy_probability: 0.999
  temperature: 1.7
  search_length: 10
  time_limit: 20
