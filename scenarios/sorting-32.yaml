# Sorting-32 run closed loop in simulation, as the thesis ran it on its ABB arm (sections
# 3.6.3-3.6.4): the epsilon-greedy policy picks one push from the measured block poses, the
# fence executes it, the poses are measured again, and so on, for at most 30 minutes.
# The blocks, goals and planner parameters are those of the problem file
# scenarios/rearrangement/sorting-32.yaml; this file says how the world is simulated.
problem: sorting-32
execution:
  method: egreedy
simulation_duration: 1800
# The replay is a time-lapse (one frame a simulated second): at Meshcat's usual 10 frames
# a second, 30 minutes of 32 blocks make a replay.html of over 200 MB.
visualization:
  publish_period: 1.0
