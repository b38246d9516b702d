# Character Z (thesis 3.6.1): 9 blocks to the cells of the letter (font:
# planning/rearrangement/font.py, cell pitch 5) by linear assignment,
# weights [1, 1, 5], within 0.1.
#   ooo
#     o
#    o 
#   o  
#   ooo
name: character-z
description: Arrange 9 blocks into the letter Z (thesis 3.6.1).
workspace:
  size: [40, 40]
  margin: 2
objects:
  - name: block
    color: gray
    size: [4, 4]
    symmetry: 4
    count: 9
initial:
  kind: random
  seed: 0
pusher:
  size: [0.5, 3]
goals:
  - kind: assignment
    object_class: block
    weights: [1, 1, 5]
    tolerance: 0.1
    goals:
      - [-5, 10, 0]
      - [0, 10, 0]
      - [5, 10, 0]
      - [5, 5, 0]
      - [0, 0, 0]
      - [-5, -5, 0]
      - [-5, -10, 0]
      - [0, -10, 0]
      - [5, -10, 0]
planner:
  method: ils
  velocity_set: nesw
  greedy_distance: 20
  random_distance: 4
  greedy_probability: 0.999
  temperature: 1.7
  search_length: 10
  time_limit: 20
