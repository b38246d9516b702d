"""The detector process: one pupil-apriltags `Detector` for the life of the process (its
destruction frees the tag family before the detector and can segfault, so the process
ends with `os._exit` and never destroys it).

It is started as `python -m hardware.apriltag.worker FD` (not by multiprocessing, whose
spawn re-imports the user's main script) and talks over the socket FD
(`multiprocessing.connection`): first the spec, then simulated frames
(`("frame", k, wall_capture, t_capture, gray)`); with a device (`spec["source"]`) the
process opens it through OpenCV and captures itself, at most `rate_hz` frames a second.
Either way each frame goes out as
`("result", k, wall_capture, t_capture, poses, stats)`, `poses` mapping the tracked body's
index to its planar X_WB (4 x 4). A device that cannot be opened or read is reported once
as `("error", message)`; `("ready", info)` follows start-up.
"""

from __future__ import annotations

import os
import time

import numpy as np

from hardware.apriltag.estimate import body_pose, tag_pose_plane, tag_pose_pnp


def device_argument(source: str) -> int | str:
    """OpenCV's VideoCapture argument: an integer index ("0") or a path or URL."""
    return int(source) if source.strip().isdigit() else source


class FrameProcessor:
    """Realism (simulated frames only), detection and the bodies' poses of one frame."""

    def __init__(self, spec: dict):
        from pupil_apriltags import Detector

        self.spec = spec
        self.detector = Detector(families=spec["family"], nthreads=spec["nthreads"],
                                 quad_decimate=spec["quad_decimate"],
                                 decode_sharpening=spec["decode_sharpening"],
                                 refine_edges=1)
        self.intrinsics = tuple(spec["intrinsics"])
        self.distortion = np.asarray(spec["distortion"], dtype=float)
        self.X_WC = np.asarray(spec["X_WC"])

    def degrade(self, gray: np.ndarray, k: int) -> np.ndarray:
        """Downsampling of a supersampled render, blur and noise (seeded by frame)."""
        import cv2

        s = self.spec
        if gray.shape[1] != s["width"] or gray.shape[0] != s["height"]:
            gray = cv2.resize(gray, (s["width"], s["height"]), interpolation=cv2.INTER_AREA)
        if s["blur"] > 0:
            gray = cv2.GaussianBlur(gray, (0, 0), s["blur"])
        if s["noise"] > 0:
            rng = np.random.default_rng([s["seed"], k])
            noisy = gray.astype(np.float32) + rng.normal(0.0, s["noise"], gray.shape)
            gray = np.clip(np.rint(noisy), 0, 255).astype(np.uint8)
        return np.ascontiguousarray(gray)

    def process(self, gray: np.ndarray) -> tuple[dict[int, np.ndarray], dict]:
        s = self.spec
        fx, fy, cx, cy = self.intrinsics
        pnp = s["method"] == "pnp"
        start = time.perf_counter()
        detections = self.detector.detect(gray, pnp, (fx, fy, cx + 0.5, cy + 0.5),
                                          s["tag_size"])
        ms = 1e3 * (time.perf_counter() - start)
        stats = dict(detections=len(detections), unknown=0, rejected=0, duplicate=0, ms=ms)
        seen: dict[int, list] = {}
        for d in detections:
            if d.tag_id not in s["tags"]:
                stats["unknown"] += 1
            elif d.hamming > s["max_hamming"]:
                stats["rejected"] += 1
            else:
                seen.setdefault(d.tag_id, []).append(d)
        poses = {}
        for tag_id, found in seen.items():
            if len(found) > 1:
                stats["duplicate"] += len(found)
                continue
            d = found[0]
            index, z_tag, X_TB, z_body = s["tags"][tag_id]
            if pnp:
                X_WT = tag_pose_pnp(d.pose_R, d.pose_t, self.X_WC, z_tag)
            else:
                fit = tag_pose_plane(d.corners, self.intrinsics, self.distortion, self.X_WC,
                                     z_tag, s["tag_size"])
                if fit is None or fit[1] > s["max_residual"] * s["tag_size"]:
                    stats["rejected"] += 1
                    continue
                X_WT = fit[0]
            poses[index] = body_pose(X_WT, np.asarray(X_TB), z_body)
        return poses, stats


class _Stopped(Exception):
    pass


def _next(conn, timeout: float | None):
    """The next message from the Diagram (None if none within `timeout`); `_Stopped` on
    "stop" or when the Diagram's end is closed (its process ended)."""
    try:
        if timeout is not None and not conn.poll(timeout):
            return None
        message = conn.recv()
    except (EOFError, OSError):
        raise _Stopped from None
    if message[0] == "stop":
        raise _Stopped
    return message


def run(conn) -> None:
    """The process's main: the spec, then simulated frames, or a device's."""
    code = 0
    try:
        spec = conn.recv()
        if spec["source"]:
            _run_device(spec, conn)
        else:
            processor = FrameProcessor(spec)
            conn.send(("ready", {}))
            while True:
                message = _next(conn, 1.0)
                if message is None:
                    continue
                _, k, wall_capture, t_capture, gray = message
                poses, stats = processor.process(processor.degrade(gray, k))
                conn.send(("result", k, wall_capture, t_capture, poses, stats))
    except (_Stopped, EOFError, BrokenPipeError):
        pass
    except Exception as e:  # reported to the Diagram, which raises it
        code = 1
        try:
            conn.send(("error", f"{type(e).__name__}: {e}"))
        except OSError:
            pass
    os._exit(code)


def _run_device(spec: dict, conn) -> None:
    import cv2

    source = spec["source"]
    capture = cv2.VideoCapture(device_argument(source))
    if not capture.isOpened():
        conn.send(("error", f"pose_source.source: cannot open camera '{source}' (is it "
                            "connected, and readable by this user?)"))
        return
    capture.set(cv2.CAP_PROP_FRAME_WIDTH, spec["width"])
    capture.set(cv2.CAP_PROP_FRAME_HEIGHT, spec["height"])
    deadline = time.monotonic() + spec["startup_timeout"]
    ok, frame = capture.read()
    while not ok and time.monotonic() < deadline:
        time.sleep(0.05)
        ok, frame = capture.read()
    if not ok:
        conn.send(("error", f"pose_source.source: camera '{source}' opened but gave no "
                            f"frame within {spec['startup_timeout']:g} s"))
        return
    if frame.shape[1] != spec["width"] or frame.shape[0] != spec["height"]:
        conn.send(("error", f"pose_source.width: camera '{source}' gives "
                            f"{frame.shape[1]} x {frame.shape[0]} frames, not the configured "
                            f"{spec['width']} x {spec['height']} of camera_intrinsics"))
        return
    processor = FrameProcessor(spec)
    conn.send(("ready", {"width": frame.shape[1], "height": frame.shape[0]}))
    period, due, k, failures = 1.0 / spec["rate_hz"], 0.0, 0, 0
    try:
        while True:
            _next(conn, 0.0)
            ok, frame = capture.read()
            wall_capture = time.monotonic()
            if not ok:
                failures += 1
                if failures * 0.05 > spec["startup_timeout"]:
                    conn.send(("error", f"pose_source.source: camera '{source}' stopped "
                                        "giving frames"))
                    return
                time.sleep(0.05)
                continue
            failures = 0
            if wall_capture < due:
                continue
            due = max(due + period, wall_capture - period)
            gray = frame if frame.ndim == 2 else cv2.cvtColor(frame, cv2.COLOR_BGR2GRAY)
            poses, stats = processor.process(gray)
            conn.send(("result", k, wall_capture, float("nan"), poses, stats))
            k += 1
    finally:
        capture.release()


if __name__ == "__main__":
    import sys
    from multiprocessing.connection import Connection

    run(Connection(int(sys.argv[1])))
