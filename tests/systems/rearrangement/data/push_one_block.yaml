# A small physical-units problem for closed-loop tests: push one 25.4 mm block 60 mm to
# its goal past a second block that must stay where it is.
name: push-one-block
description: One block to a goal 60 mm away; a second block stays put.
workspace:
  center: [0, 0]
  size: [0.24, 0.18]
  margin: 0.02
objects:
  - name: mover
    color: red
    size: [0.0254, 0.0254]
    symmetry: 4
    count: 1
    poses: [[-0.03, 0.0, 0.2]]
  - name: bystander
    color: blue
    size: [0.0254, 0.0254]
    symmetry: 4
    count: 1
    poses: [[0.0, 0.06, 0.0]]
pusher:
  size: [0.003, 0.01905]
goals:
  - kind: euclidean
    object_class: mover
    weights: [1, 1, 0]
    tolerance: 0.01
    goals:
      - [0.03, 0.0, 0]
  - kind: euclidean
    object_class: bystander
    weights: [1, 1, 0]
    tolerance: 0.01
    goals:
      - [0.0, 0.06, 0]
planner:
  method: egreedy
  velocity_set: nesw
  greedy_distance: 0.1
  random_distance: 0.02
  greedy_probability: 0.9
  time_limit: 60
