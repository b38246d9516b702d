"""A bench for the camera (tests, `benchmarks/apriltag.py`): tagged blocks sliding on the
table plane (PlanarJoints, as in the rearrangement station) under an `AprilTagCamera`, and
the error of each measured pose against the true one, frame by frame."""

from __future__ import annotations

import dataclasses as dc
import math

import numpy as np
from pydrake.geometry import Box, ProximityProperties
from pydrake.math import RigidTransform
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.multibody.tree import FixedOffsetFrame, PlanarJoint, SpatialInertia
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from hardware.apriltag.camera import AprilTagCamera, AprilTagPoseSource


@dc.dataclass
class TagBench:
    simulator: Simulator
    source: AprilTagPoseSource
    joints: list[PlanarJoint]
    camera: AprilTagCamera

    def measure(self, poses: np.ndarray) -> tuple[np.ndarray, float]:
        """Puts the blocks at `poses` ((n, 3) x, y, yaw), advances until a frame captured
        there is published; (n, 3) measured poses (NaN: not detected) and the frame's
        capture time."""
        from hardware.pose_source import planar_pose

        root = self.simulator.get_mutable_context()
        plant_context = self.joints[0].GetParentPlant().GetMyMutableContextFromRoot(root)
        for joint, (x, y, yaw) in zip(self.joints, poses, strict=True):
            joint.set_pose(plant_context, np.array([x, y]), yaw)
            joint.set_translational_velocity(plant_context, np.zeros(2))
            joint.set_angular_velocity(plant_context, 0.0)
        period = 1.0 / self.camera.rate_hz
        start = root.get_time()
        k = math.floor(start / period + 1e-9) + 1
        capture = k * period
        frames = max(1, math.ceil(self.camera.latency / period - 1e-9))
        self.simulator.AdvanceTo(capture + frames * period + 1e-6)
        source_context = self.source.GetMyContextFromRoot(root)
        measured = np.full((len(self.joints), 3), np.nan)
        for i, joint in enumerate(self.joints):
            m = self.source.GetOutputPort(f"{joint.name()}.pose_measured").Eval(source_context)
            if m.valid and abs(m.stamp - capture) < 1e-9:
                measured[i] = planar_pose(m.pose)
        return measured, capture


def build_bench(camera: AprilTagCamera, num_blocks: int, size: float = 0.0254,
                seed: int = 0) -> TagBench:
    """`num_blocks` cubes of edge `size` on the plane z = 0, seen by `camera`."""
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(MultibodyPlantConfig(time_step=0.01), builder)
    joints = []
    for i in range(num_blocks):
        name = f"block_{i}"
        model = plant.AddModelInstance(name)
        body = plant.AddRigidBody(name, model,
                                  SpatialInertia.SolidBoxWithMass(0.01, size, size, size))
        plant.RegisterCollisionGeometry(body, RigidTransform(), Box(size, size, size),
                                        f"{name}_collision", ProximityProperties())
        plant.RegisterVisualGeometry(body, RigidTransform(), Box(size, size, size),
                                     f"{name}_visual", np.array([0.8, 0.2, 0.2, 1.0]))
        plane = plant.AddFrame(FixedOffsetFrame(f"{name}_plane", plant.world_frame(),
                                                RigidTransform([0, 0, size / 2]), model))
        joints.append(plant.AddJoint(PlanarJoint(name, plane, body.body_frame(),
                                                 np.array([1.0, 1.0, 1.0]))))
    plant.Finalize()
    source = camera.add_to(builder, plant, [j.name() for j in joints], seed)
    simulator = Simulator(builder.Build())
    simulator.Initialize()
    return TagBench(simulator, source, joints, camera)


def random_poses(rng: np.random.Generator, num_blocks: int, half_extent: tuple[float, float],
                 center: tuple[float, float] = (0.0, 0.0), size: float = 0.0254
                 ) -> np.ndarray:
    """(n, 3) non-overlapping poses: one block in each cell of a near-square grid over the
    rectangle (centre +- half_extent), jittered within its cell, any yaw."""
    columns = math.ceil(math.sqrt(num_blocks * half_extent[0] / half_extent[1]))
    rows = math.ceil(num_blocks / columns)
    cell = np.array([2 * half_extent[0] / columns, 2 * half_extent[1] / rows])
    slack = np.maximum(cell - size * math.sqrt(2), 0.0) / 2
    cells = rng.permutation(rows * columns)[:num_blocks]
    poses = []
    for c in cells:
        middle = (np.array([c % columns + 0.5, c // columns + 0.5]) * cell
                  - np.array(half_extent) + np.array(center))
        poses.append([*(middle + rng.uniform(-slack, slack)), rng.uniform(-math.pi, math.pi)])
    return np.array(poses)


def errors(true: np.ndarray, measured: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Position errors (m) and absolute yaw errors (rad) of the detected rows."""
    found = ~np.isnan(measured[:, 0])
    d = measured[found] - true[found]
    yaw = np.abs((d[:, 2] + math.pi) % (2 * math.pi) - math.pi)
    return np.hypot(d[:, 0], d[:, 1]), yaw
