# Word-IcRa (thesis 3.6.3), metres: 9 blue, 6 yellow, 10 red and 7 green blocks of
# 25.4 mm into the letters I, c, R, a (font: planning/rearrangement/font.py, pitch
# 30 mm) by linear assignment per letter, weights [1, 1, 31.75 mm], within 3 mm.
# Random start (seed 0), packing factor 0.20.
name: word-icra
description: Arrange 32 blocks into the word IcRa, the physical problem (thesis 3.6.3).
workspace:
  center: [0, -0.495]
  size: [0.42, 0.31]
  margin: 0.02
objects:
  - name: letter-I
    color: blue
    size: [0.0254, 0.0254]
    symmetry: 4
    count: 9
  - name: letter-c
    color: yellow
    size: [0.0254, 0.0254]
    symmetry: 4
    count: 6
  - name: letter-R
    color: red
    size: [0.0254, 0.0254]
    symmetry: 4
    count: 10
  - name: letter-a
    color: green
    size: [0.0254, 0.0254]
    symmetry: 4
    count: 7
initial:
  kind: random
  seed: 0
pusher:
  size: [0.003, 0.01905]
goals:
  - kind: assignment
    object_class: letter-I
    weights: [1, 1, 0.03175]
    tolerance: 0.003
    goals:
      - [-0.174, -0.435, 0]
      - [-0.144, -0.435, 0]
      - [-0.114, -0.435, 0]
      - [-0.144, -0.465, 0]
      - [-0.144, -0.495, 0]
      - [-0.144, -0.525, 0]
      - [-0.174, -0.555, 0]
      - [-0.144, -0.555, 0]
      - [-0.114, -0.555, 0]
  - kind: assignment
    object_class: letter-c
    weights: [1, 1, 0.03175]
    tolerance: 0.003
    goals:
      - [-0.078, -0.465, 0]
      - [-0.048, -0.465, 0]
      - [-0.078, -0.495, 0]
      - [-0.078, -0.525, 0]
      - [-0.078, -0.555, 0]
      - [-0.048, -0.555, 0]
  - kind: assignment
    object_class: letter-R
    weights: [1, 1, 0.03175]
    tolerance: 0.003
    goals:
      - [-0.012, -0.435, 0]
      - [0.018, -0.435, 0]
      - [-0.012, -0.465, 0]
      - [0.048, -0.465, 0]
      - [-0.012, -0.495, 0]
      - [0.018, -0.495, 0]
      - [-0.012, -0.525, 0]
      - [0.048, -0.525, 0]
      - [-0.012, -0.555, 0]
      - [0.048, -0.555, 0]
  - kind: assignment
    object_class: letter-a
    weights: [1, 1, 0.03175]
    tolerance: 0.003
    goals:
      - [0.114, -0.495, 0]
      - [0.144, -0.495, 0]
      - [0.084, -0.525, 0]
      - [0.144, -0.525, 0]
      - [0.114, -0.555, 0]
      - [0.144, -0.555, 0]
      - [0.174, -0.555, 0]
planner:
  method: egreedy
  velocity_set: nesw
  greedy_distance: 0.1
  random_distance: 0.025
  greedy_probability: 0.9999
  temperature: 1.7
  search_length: 10
  time_limit: 1800
  stuck_samples: 20
