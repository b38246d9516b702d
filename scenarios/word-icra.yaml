# Word-IcRa run closed loop in simulation (thesis sections 3.6.3-3.6.4): 32 blocks spell
# "IcRa", one push at a time from measured poses, for at most 30 minutes. Blocks, goals and
# planner parameters: scenarios/rearrangement/word-icra.yaml.
base: sorting-32.yaml
problem: word-icra
