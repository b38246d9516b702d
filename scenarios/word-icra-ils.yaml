# Word-IcRa closed loop with ILS instead of the thesis' epsilon-greedy policy: before each
# push, half a second of Iterated Local Search from the measured poses, and its first
# action is executed (replanning instead of the open-loop execution that made the thesis
# run epsilon-greedy on hardware, section 3.6.4). Measured: much worse than epsilon-greedy
# (README, Table 3.4), as an ILS plan's first action is often a random one. Everything
# else as word-icra.yaml.
base: word-icra.yaml
execution:
  method: ils
  replan_time_limit: 0.5
