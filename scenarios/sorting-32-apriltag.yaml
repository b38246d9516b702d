# Sorting-32 closed loop with the blocks tracked as the thesis tracked them (3.6.3):
# AprilTags (tag36h11, id i on block i, covering its bottom face) seen from under the
# transparent table by a simulated camera (Drake RgbdSensor, headless VTK) 0.5 m below the
# workspace centre, detected by pupil-apriltags in a worker process. 1280 x 720 at 900 px
# focal length sees 0.71 x 0.40 m at the tag plane (the workspace with its band is
# 0.46 x 0.35 m); 5 frames a second keeps the rendering of 32 blocks affordable.
base: sorting-32.yaml
pose_source: !AprilTagCamera
  X_WC: {translation: [0, -0.495, -0.5]}
  width: 1280
  height: 720
  focal_length: 900
  rate_hz: 5
  latency: 0.2
