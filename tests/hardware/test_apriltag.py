"""The AprilTag camera pose source (thesis 3.6.3: tags under the blocks, a camera under the
transparent table): tag images, accuracy on rendered Drake frames, configuration errors, a
real camera's path (a video file through OpenCV), and a closed-loop push with the camera."""

import json
import math
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pupil_apriltags")
cv2 = pytest.importorskip("cv2")

from pydrake.systems.analysis import Simulator  # noqa: E402

from hardware.apriltag.camera import AprilTagCamera  # noqa: E402
from hardware.apriltag.estimate import fit_planar, rot_z  # noqa: E402
from hardware.apriltag.scene import build_bench, errors, random_poses  # noqa: E402
from hardware.apriltag.tags import FAMILIES, corner_points, tag_image  # noqa: E402
from systems.cli import main  # noqa: E402

DATA = Path(__file__).parent / "data"
RUN_SCENARIO = DATA / "push_one_block_apriltag.yaml"
ROOT = Path(__file__).resolve().parents[2]

# Detection runs in a child process that exits without destroying its Detectors (their
# destruction crashes), so a test process never owns one.
_DECODE = """
import json, os, sys
import cv2, numpy as np
from pupil_apriltags import Detector
from hardware.apriltag.tags import tag_image
out, detectors = [], {}
for family, tag_id, angle in json.loads(sys.argv[1]):
    tag = tag_image(family, tag_id, 12)
    canvas = np.full((400, 400), 255, np.uint8)
    o = (400 - tag.shape[0]) // 2
    canvas[o:o + tag.shape[0], o:o + tag.shape[1]] = tag
    M = cv2.getRotationMatrix2D((199.5, 199.5), angle, 1.0)
    image = cv2.warpAffine(canvas, M, (400, 400), flags=cv2.INTER_LINEAR, borderValue=255)
    detector = detectors.setdefault(family, Detector(families=family))
    found = detector.detect(image)
    out.append([[int(d.tag_id), int(d.hamming), np.asarray(d.corners).tolist()]
                for d in found])
print(json.dumps(out), flush=True)
os._exit(0)  # never destroy a Detector
"""


def test_rendered_tags_decode_to_their_id_at_the_drawn_yaw():
    cases = [["tag36h11", 0, 0.0], ["tag36h11", 7, 30.0], ["tag36h11", 586, -120.0],
             ["tag36h11", 31, 90.0], ["tag25h9", 3, 45.0], ["tag16h5", 11, 170.0]]
    result = subprocess.run([sys.executable, "-c", _DECODE, json.dumps(cases)], cwd=ROOT,
                            capture_output=True, text=True, timeout=120, check=True)
    for (family, tag_id, angle), found in zip(cases, json.loads(result.stdout), strict=True):
        assert [(i, h) for i, h, _ in found] == [(tag_id, 0)], (family, tag_id)
        corners = np.array(found[0][2])
        # The tag frame's x right, y down are the image's before the turn; a turn
        # counter-clockwise on screen by `angle` is -angle about the image's z (into it).
        side = 12 * (FAMILIES[family].data_cells + 2)
        yaw, _, rms = fit_planar(corner_points(side), corners)
        assert rms < 1.0
        assert math.degrees(yaw) == pytest.approx(-angle, abs=0.5)
        assert tag_image(family, tag_id).shape[0] == FAMILIES[family].cells * 32


def test_planar_fit_recovers_a_known_pose():
    model = corner_points(0.02)
    R = rot_z(0.7)[:2, :2]
    yaw, t, rms = fit_planar(model, model @ R.T + [0.1, -0.2])
    assert yaw == pytest.approx(0.7) and t == pytest.approx([0.1, -0.2]) and rms < 1e-12


def test_rendered_frames_meet_the_accuracy_targets_at_half_a_metre():
    """Drake RgbdSensor frames of 25.4 mm blocks 0.5 m above the camera (1280 x 720,
    fx 900, blur 0.8 px, noise 2 levels): p95 position < 1 mm, p95 yaw < 0.5 degree,
    >= 99 % detected."""
    bench = build_bench(AprilTagCamera(), 8)
    rng = np.random.default_rng(7)
    position, yaw, total = [], [], 0
    try:
        for _ in range(8):
            true = random_poses(rng, 8, (0.30, 0.16))
            measured, _ = bench.measure(true)
            p, y = errors(true, measured)
            position += list(p)
            yaw += list(y)
            total += len(true)
    finally:
        bench.source.close()
    assert len(position) >= 0.99 * total
    assert np.percentile(position, 95) < 1e-3 and max(position) < 1e-3
    assert np.degrees(np.percentile(yaw, 95)) < 0.5 and np.degrees(max(yaw)) < 1.0


def _write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "camera.yaml"
    path.write_text(f"base: {RUN_SCENARIO}\n{text}")
    return path


@pytest.mark.parametrize("field, value, expected", [
    ("rate_hz", "0", "expected a positive number"),
    ("family", "tag99h1", "expected one of"),
    ("tag_fraction", "1.5", "expected a number in (0, 1]"),
    ("camera_intrinsics", "[900, 900, 640]", "expected a list of 0 or 4 numbers"),
    ("quad_decimate", "0.5", "expected a number >= 1"),
])
def test_invalid_values_exit_2_with_the_file_line_and_field(tmp_path, capsys, field, value,
                                                           expected):
    path = _write(tmp_path, f"pose_source: !AprilTagCamera\n  {field}: {value}\n")
    assert main(["run", str(path), "--no-replay", "--quiet",
                 "--output-dir", str(tmp_path / "runs")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert f"camera.yaml:3: pose_source.{field}: {expected}" in err
    assert not (tmp_path / "runs").exists()


@pytest.mark.parametrize("text, expected", [
    ("  source: /dev/video_none\n  camera_intrinsics: [900, 900, 639.5, 359.5]\n",
     "pose_source.source: cannot open camera '/dev/video_none'"),
    ("  source: '7'\n", "pose_source.camera_intrinsics: expected the calibrated"),
    ("  tag_ids: {block_9: 3}\n", "pose_source.tag_ids: no tracked body named ['block_9']"),
    ("  tag_ids: {block_0: 1}\n", "pose_source.tag_ids: every body needs its own tag"),
])
def test_a_camera_that_cannot_start_exits_2_before_any_run_folder(tmp_path, capsys, text,
                                                                  expected):
    path = _write(tmp_path, f"pose_source: !AprilTagCamera\n{text}")
    assert main(["run", str(path), "--no-replay", "--quiet",
                 "--output-dir", str(tmp_path / "runs")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and expected in err, err
    assert not any((tmp_path / "runs").glob("*"))  # the output root is checked, no run


def test_a_real_camera_source_is_read_through_opencv(tmp_path):
    """The device path without a device: OpenCV opens a video file the same way. A
    100 mm block's tag (whole image 100 mm) 0.5 m above a 500 px camera spans 100 px."""
    tag = cv2.resize(tag_image("tag36h11", 0, 10), (100, 100), interpolation=cv2.INTER_AREA)
    frame = np.full((480, 640), 255, np.uint8)
    frame[190:290, 270:370] = tag  # centred on the principal point (319.5, 239.5)
    video = tmp_path / "camera.avi"
    writer = cv2.VideoWriter(str(video), cv2.VideoWriter_fourcc(*"MJPG"), 30, (640, 480))
    assert writer.isOpened()
    for _ in range(120):
        writer.write(cv2.cvtColor(frame, cv2.COLOR_GRAY2BGR))
    writer.release()
    camera = AprilTagCamera(source=str(video), width=640, height=480,
                            camera_intrinsics=[500, 500, 319.5, 239.5], rate_hz=20,
                            blur=0, noise=0, startup_timeout=3.0)
    bench = build_bench(camera, 1, size=0.1)
    try:
        context = bench.simulator.get_mutable_context()
        port = bench.source.GetOutputPort("block_0.pose_measured")
        deadline = time.monotonic() + 10.0
        while not port.Eval(bench.source.GetMyContextFromRoot(context)).valid:
            assert time.monotonic() < deadline, "no pose from the video"
            bench.simulator.AdvanceTo(context.get_time() + 0.05)
            time.sleep(0.02)
        m = port.Eval(bench.source.GetMyContextFromRoot(context))
    finally:
        bench.source.close()
    from hardware.pose_source import planar_pose

    x, y, yaw = planar_pose(m.pose)
    assert abs(x) < 1e-3 and abs(y) < 1e-3 and abs(yaw) < math.radians(1.0)
    assert m.stamp <= context.get_time()


def test_closed_loop_push_with_the_camera_tracks_the_true_poses():
    """push_one_block closed loop, the blocks measured by the simulated camera: the goal is
    reached, and every published pose matches the true pose at its capture time."""
    from planning.rearrangement.instance import make_instance
    from systems.rearrangement.diagram import build_rearrangement_diagram
    from systems.rearrangement.problem_files import load_problem
    from systems.rearrangement.scenario import load_rearrangement_scenario

    scenario = load_rearrangement_scenario(RUN_SCENARIO)
    assert isinstance(scenario.pose_source, AprilTagCamera)
    instance = make_instance(load_problem(scenario.problem))
    built = build_rearrangement_diagram(scenario, instance)
    station = built.station
    inspector = station.scene_graph.model_inspector()
    table = [g for g in inspector.GetAllGeometryIds() if inspector.GetName(g) == "table_visual"]
    assert inspector.GetPerceptionProperties(table[0]) is None  # the camera sees through
    simulator = Simulator(built.diagram)
    root = simulator.get_mutable_context()
    built.initialize(root)
    true_at: dict[float, np.ndarray] = {}
    measured: dict[float, np.ndarray] = {}
    source = station.pose_source
    ports = [source.GetOutputPort(f"{b}.pose_measured") for b in station.blocks]

    def monitor(context):
        t = round(context.get_time(), 6)
        true_at[t] = station.true_block_poses(context)
        for i, port in enumerate(ports):
            m = port.Eval(source.GetMyContextFromRoot(context))
            if m.valid:
                from hardware.pose_source import planar_pose

                measured.setdefault(round(m.stamp, 6), np.full((len(ports), 3), np.nan))[i] = \
                    planar_pose(m.pose)
        from pydrake.systems.framework import EventStatus

        return EventStatus.DidNothing()

    simulator.set_monitor(monitor)
    simulator.Initialize()
    controller_context = built.controller.GetMyContextFromRoot(root)
    try:
        while root.get_time() < 40 and built.controller.state(controller_context).phase != "done":
            simulator.AdvanceTo(root.get_time() + 0.5)
    finally:
        source.close()
    state = built.controller.state(controller_context)
    assert state.phase == "done" and state.reason == "goal reached (measured)"
    assert instance.objective.evaluate(station.true_block_poses(root)).success
    position, yaw = [], []
    for stamp, poses in measured.items():
        if stamp in true_at:
            p, y = errors(true_at[stamp], poses)
            position += list(p)
            yaw += list(y)
    assert len(position) > 100  # 10 Hz, two blocks, several seconds of pushing
    # With the fence next to a tag.
    assert max(position) < 1e-3
    assert np.degrees(np.percentile(yaw, 95)) < 0.5 and np.degrees(max(yaw)) < 2.0
    sent, missed = source.packet_counts(source.GetMyContextFromRoot(root))
    assert sent > 100 and missed <= 0.01 * sent
