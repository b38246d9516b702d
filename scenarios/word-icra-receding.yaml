# Word-IcRa closed loop with the receding-horizon ILS executor (beyond the thesis, which
# could not execute ILS on hardware, section 3.6.4): the controller keeps the current ILS
# plan, re-plans from the measured poses warm-started with the plan's remainder (1 CPU s of
# ILS), and executes the next action only if the plan predicts a lower cost after it than
# now (planning/rearrangement/receding.py; receding_rule below). Everything else as
# word-icra.yaml.
base: word-icra.yaml
execution:
  method: receding
  replan_time_limit: 1.0
  # Execute the next action if the plan predicts a lower cost at its end than now (in
  # Box2D the executor then spends its pushes as ILS does; "next" is measured slower).
  receding_rule: final
