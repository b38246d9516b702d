# Closed-loop test scenario: the small problem next to this file, in Drake.
problem: push_one_block.yaml
execution:
  method: egreedy
  max_pushes: 30
simulation_duration: 60
