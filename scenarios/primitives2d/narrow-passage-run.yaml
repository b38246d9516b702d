# Plan the Narrow Passage (narrow-passage.yaml) with RRT and execute the plan open loop in Drake:
# `primitives run scenarios/primitives2d/narrow-passage-run.yaml`. The object is a 3.5 x 2 box on a
# PlanarJoint whose viscous damping D = damping * A^-1 (A = diag(1, 1, 0.2)) stands in for
# the limit surface; the pusher is a sphere on a stiff PD x-y-z gantry following the plan's
# finger positions at `speed` along the path (see README_execute2d.md).
plan2d:
  problem: narrow-passage.yaml
  seed: 0
  time_limit: 60.0
speed: 1.0              # m/s along the path (object, finger or angle x half-diagonal)
settle_time: 0.5
object:
  mass: 0.1             # kg; the damping dominates (time constant mass / damping = 0.02 s)
  damping: 5.0          # N s/m; rotation 5 / 0.2 = 25 N m s
  thickness: 1.0
  hydroelastic_modulus: 1.0e7
  dissipation: 10.0
finger:
  radius: 0.03
  preload: 0.01          # m: 3 mm gave too little normal force where the plan drags or squeezes (README_exec2d.md)
  kp: 1.0e5
  kd: 600.0
  carriage_mass: 1.0
  force_limit: 100.0
  clearance: 0.05
  lift_height: 1.0
  transit_speed: 2.0
plant_config:
  time_step: 0.002
  contact_model: hydroelastic_with_fallback
  discrete_contact_approximation: sap
simulation_duration: .inf   # the whole plan and settle_time; --duration cuts it short
publish_period: 0.02
