# Singulate (thesis 3.6.1): the block nearest the centre to [0, 0] within 0.5, the
# 32 others assigned to the quadrant centres [+-9, +-9] (each taken by 8) within 9;
# packing factor 33 * 16 / 36^2 = 0.41 of the in-bounds area.
name: singulate
description: Singulate the block nearest the centre from 32 others (thesis 3.6.1).
workspace:
  size: [40, 40]
  margin: 2
objects:
  - name: block
    color: gray
    size: [4, 4]
    symmetry: 4
    count: 33
initial:
  kind: random
  seed: 0
pusher:
  size: [0.5, 3]
goals:
  - kind: euclidean
    object_class: block
    count: 1
    nearest_to: [0, 0]
    weights: [1, 1, 0]
    tolerance: 0.5
    goals:
      - [0, 0, 0]
  - kind: assignment
    object_class: block
    weights: [1, 1, 0]
    tolerance: 9
    goals:
      - [9, 9, 0]
      - [-9, 9, 0]
      - [-9, -9, 0]
      - [9, -9, 0]
planner:
  method: ils
  velocity_set: nesw
  greedy_distance: 20
  random_distance: 8
  greedy_probability: 0.85
  temperature: 1.7
  search_length: 10
  time_limit: 20
