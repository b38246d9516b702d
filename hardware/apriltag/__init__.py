"""AprilTag pose source: tags under the blocks seen by a camera below a transparent table
(thesis 3.6.3). `camera.py` is the scenario tag and the Diagram's system, `worker.py` the
detector process, `tags.py` the tag images, `estimate.py` the planar pose from a
detection. Only `camera.py` imports Drake; OpenCV and pupil-apriltags are imported where
used (the `[hardware]` extra)."""
