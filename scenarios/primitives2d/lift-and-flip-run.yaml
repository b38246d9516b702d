# Plan Lift and Flip (lift-and-flip.yaml) with RRT and execute the plan open loop in Drake:
# `primitives run scenarios/primitives2d/lift-and-flip-run.yaml`. The vertical plane: the plan's
# x-y plane is Drake's x-z plane (gravity -z). The 1.0 x 0.5, 1 kg rectangle is a box on a
# PlanarJoint in that plane (no damping: gravity and contact only), on a rigid ground box; each
# of the two fingers is a sphere on a stiff PD gantry (plan x, plan y, out of the plane; gravity
# off for the gantry) following the plan's finger positions, every gantry axis limited to
# 5.03 N (4.5 N x sqrt(1 + 0.5^2), the largest force in the plan's finger cones; with exactly
# 4.5 N the plan's first lift, which needs 4.5 N at its bound, does not start). Friction
# 0.5 finger / 1.0 ground as Drake pair values 2ab/(a+b). See README_exec2d.md.
plan2d:
  problem: lift-and-flip.yaml
  seed: 0
  time_limit: 60.0
speed: 0.25             # m/s along the path (object, finger or angle x half-diagonal)
settle_time: 0.5
object:
  mass: 1.0             # kg: the problem's (checked)
  damping: 0.0          # no limit surface in the vertical plane
  thickness: 0.5
  hydroelastic_modulus: 1.0e7
  dissipation: 10.0
finger:
  radius: 0.03
  preload: 0.002
  kp: 1.0e4
  kd: 200.0
  carriage_mass: 0.1
  force_limit: 5.03     # N per gantry axis: force_max * sqrt(1 + 0.5^2) (checked)
  clearance: 0.05
  lift_height: 0.6      # out of the plane, over the object's face (thickness / 2 + radius < 0.6)
  transit_speed: 1.0
plant_config:
  time_step: 0.002
  contact_model: hydroelastic_with_fallback
  discrete_contact_approximation: sap
simulation_duration: .inf   # the whole plan and settle_time; --duration cuts it short
publish_period: 0.02
