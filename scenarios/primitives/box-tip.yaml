# Primitives run scenario (thesis chapter 5 closed loop, `primitives run`): a point finger
# high on the -X face of a 10 cm box tips it about its +X bottom edge on a high-friction
# table to 30 degrees (0.35 rad/s for 1.5 s), holds it, brings it back (-0.35 rad/s for
# 1.5 s) and lets it rest flat, re-solving the primitives every 50 ms.
# The marker field `primitive_task:` makes this a run scenario (not a primitive scene).
name: box-tip
random_seed: 0
box:
  size: [0.1, 0.1, 0.1]
  mass: 0.5
  friction: 1.0          # box-table and box-finger 1.0: the edge and the finger stick
  initial_pose: {translation: [0.0, 0.0, 0.05]}
floor_friction: 1.0
finger:
  radius: 0.01
  friction: 1.0
  initial_position: [-0.061, 0.0, 0.08]   # 1 mm off the -X face, 3 cm below the top
finger_driver: !SimFingerGantryDriver {kp: 4.0e4, kd: 1.8e3}
pose_source: !SimOptiTrack {bodies: [box], rate_hz: 120, latency: 0.01,
                            position_noise: 0.0002, yaw_noise: 0.001}
plant_config: {time_step: 0.002, contact_model: hydroelastic_with_fallback,
               discrete_contact_approximation: sap}
primitive_task:
  segments:   # rotation about the middle of the +X bottom edge (box frame)
  - {duration: 1.5, angular_velocity: [0, 0.35, 0], point: [0.05, 0, -0.05]}   # tip up
  - {duration: 0.5}                                                            # hold
  - {duration: 1.5, angular_velocity: [0, -0.35, 0], point: [0.05, 0, -0.05]}  # back
  - {duration: 1.0}                                                            # rest
  algorithm: adjacent
  goal: {peak_tilt_deg: 30.0, peak_tilt_tolerance_deg: 5.0, max_final_tilt_deg: 2.0,
         max_final_speed: 0.01}
controller_period: 0.05
simulation_duration: 4.5
simulator_config: {target_realtime_rate: 0.0}
visualization: {publish_period: 0.02, publish_contacts: false}
