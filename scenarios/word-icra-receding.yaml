# Word-IcRa closed loop with the receding-horizon ILS executor (beyond the thesis, which
# could not execute ILS on hardware, section 3.6.4): the controller keeps the current ILS
# plan, re-plans from the measured poses warm-started with the plan's remainder (15,000
# Box2D steps of ILS, ~1 CPU s), and executes the next action only if the plan predicts a
# lower cost than now (planning/rearrangement/receding.py; receding_rule below).
# Everything else as word-icra.yaml. Session 17, 5 trials: 100 % at goal, 5 of 5 solved
# (README, Table 3.4).
base: word-icra.yaml
execution:
  method: receding
  # Plan each push for 15,000 steps of the Box2D rollout simulator per attempt (~1 CPU s
  # on the development machine) rather than for 1 CPU s itself: a CPU-time budget gets a
  # different number of rollouts on every run, and a 30-minute trial was not reproducible
  # at a fixed seed (session 16, README).
  replan_time_limit: 1.0
  replan_steps: 15000
  # Execute the next action if the plan predicts a lower cost at its end than now (in
  # Box2D the executor then spends its pushes as ILS does; "next" is measured slower).
  receding_rule: final
  # Faster free-space moves than sorting-32.yaml's (the pushes themselves stay at 50 mm/s,
  # the descent onto the blocks stays slow): 0.5 m/s above the blocks, turning at 6 rad/s
  # (the IRB 140's axis 6 is rated 7.85 rad/s) and lifting at 0.25 m/s. A push then takes
  # 1.98 s instead of 2.5 (101 pushes in 200 simulated s against 80, no top contacts), so
  # 30 minutes hold ~900 pushes; ILS needs ~700 actions for trial 0 in Box2D alone.
  travel_speed: 0.5
  yaw_speed: 6.0
  lift_speed: 0.25
  # Descend faster (session 10): 0.25 m/s from below the blocks' tops to push height (the
  # slide is watched for top contacts only while the fence passes the tops), the tops
  # passed at 30 mm/s instead of 20 (landing on a top at 40 mm/s moved a block 1.5 mm),
  # a 0.05 s pause above the pre-push pose: ~25 % more pushes in 30 minutes, and 5 trials
  # measured 93.1 % at goal, 2 of 5 solved, against 82.5 %, 0 of 5 without it (README).
  plunge_speed: 0.25
  touch_speed: 0.03
  dwell: 0.05
  # Hold 0.1 s at the push's end: the fence finishes its travel before it lifts.
  push_dwell: 0.1
  # Stop each push short by the median overshoot of the last 30 (measured from the poses
  # after each push): without it the pushed block went 1.0 mm further than Box2D predicts
  # (3 trials, 3,100 pushes; 0.9 mm for pushes under 3 mm, half of them), with it 0.2 mm
  # (trial 0, first 150 pushes), against a 3 mm goal tolerance.
  overshoot_window: 30
  # Read the poses 0.1 s after the fence is up (sorting-32.yaml: 0.2 s): the blocks have
  # stopped by then (0.1 s hold, then the lift; table damping stops a block in ~17 ms) and a
  # frame captured after the lift arrives 67 ms after it (30 Hz, 50 ms latency).
  settle_time: 0.1
  # Never the binding limit within the 30 minutes.
  max_pushes: 2000
  # Sample the fence's sideways offset within 0.2 of the largest that still meets the block
  # (the planner's default 0.5): Box2D predicts a block's travel well but not its turn when
  # the fence meets it off-centre (8-20 mm off: 0.033 rad predicted, 0.072 in Drake).
  # Session 14, 5 trials: 97.5 % at goal, 2 of 5 solved, every trial ended by 1,684 s,
  # against 93.1 %, 2 of 5 without it (README).
  offset_spread: 0.2
  # End the run only when the average of 10 pose frames puts every block 0.3 mm inside its
  # tolerance (the average's noise: 0.16 mm); until then the plans are those without it.
  # Session 14: three of five trials stopped on a measured goal with a block truly
  # 3.03-3.12 mm from its cell.
  stop_margin: 0.0003
  confirm_frames: 10
# A 10 ms plant step instead of sorting-32.yaml's 20 ms: at 20 ms the fence's contact with
# an 11 g block resolves in jumps (a 3 mm face-on push moved a block 5.4 mm along, 5 mm
# sideways and turned it 0.16 rad in one step), which a 3 mm goal tolerance cannot absorb;
# at 10 ms (and at 5 ms alike) the same pushes move it 3.6, 11.1 and 31.0 mm for 3, 10 and
# 30 mm (Box2D: 3.0, 10.0, 29.7), with no sideways jump.
plant_config:
  time_step: 0.01
  contact_model: hydroelastic_with_fallback
  discrete_contact_approximation: sap
