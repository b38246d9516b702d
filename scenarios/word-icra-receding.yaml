# Word-IcRa closed loop with the receding-horizon ILS executor (beyond the thesis, which
# could not execute ILS on hardware, section 3.6.4): the controller keeps the current ILS
# plan, re-plans from the measured poses warm-started with the plan's remainder (1 s of
# ILS), and executes the next action only if the plan predicts a lower cost after it than
# now (planning/rearrangement/receding.py). Everything else as word-icra.yaml.
base: word-icra.yaml
execution:
  method: receding
  replan_time_limit: 1.0
