"""The AprilTag camera's accuracy on frames rendered by Drake's RgbdSensor (headless VTK):
25.4 mm blocks (tag36h11 covering the bottom face: an 20.3 mm black square) at random
positions and yaws in the field of view of the camera 0.5 m below the tag plane
(1280 x 720, fx 900, blur 0.8 px, noise 2 grey levels), detected by pupil-apriltags in its
worker process, the pose from the corners on the tag plane (or AprilTag's own pose with
`--method pnp`).

    python benchmarks/apriltag.py [--frames N] [--blocks N] [--method plane|pnp] [--seed N]

Prints the position and yaw errors (p50/p95/max), the detection rate and the detector's
milliseconds per frame beside the targets; writes benchmarks/results/apriltag.json
(apriltag-pnp.json for pnp).
"""

import argparse
import atexit
import functools
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from hardware.apriltag.camera import AprilTagCamera  # noqa: E402
from hardware.apriltag.scene import build_bench, errors, random_poses  # noqa: E402
from systems.sweep import add_sweep_arguments, run_sweep  # noqa: E402

TARGETS = {"position_p95_mm": 1.0, "position_max_mm": 1.0, "yaw_p95_deg": 0.5,
           "yaw_max_deg": 1.0, "detected": 0.99, "detect_ms_p50": 40.0}


FRAMES_PER_TASK = 10
"""Frames per sweep task (each task has its own random poses: seed (seed, chunk))."""


@functools.cache
def _bench(method: str, blocks: int, seed: int):
    """The tagged blocks, the camera and its detector process, built once per process."""
    bench = build_bench(AprilTagCamera(method=method), blocks, seed=seed)
    atexit.register(bench.source.close)
    return bench


def trial(task: dict, stop=None) -> dict:
    """Position (mm) and yaw (deg) errors of `task["frames"]` frames of random poses, and
    the detector's timing."""
    bench = _bench(task["method"], task["blocks"], task["seed"])
    rng = np.random.default_rng([task["seed"], task["chunk"]])
    position, yaw, total = [], [], 0
    for _ in range(task["frames"]):
        true = random_poses(rng, task["blocks"], (0.32, 0.17))
        measured, _ = bench.measure(true)
        p, y = errors(true, measured)
        position += [float(v) for v in p * 1e3]
        yaw += [float(v) for v in np.degrees(y)]
        total += len(true)
    status = bench.source.status(bench.source.GetMyContextFromRoot(
        bench.simulator.get_context()))
    return {"position_mm": position, "yaw_deg": yaw, "samples": total,
            "detect_ms_p50": status.get("detect_ms_p50", math.nan),
            "detect_ms_p95": status.get("detect_ms_p95", math.nan)}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=60)
    parser.add_argument("--blocks", type=int, default=12)
    parser.add_argument("--method", choices=["plane", "pnp"], default="plane")
    parser.add_argument("--seed", type=int, default=0)
    add_sweep_arguments(parser, timing=True)
    args = parser.parse_args(argv)
    camera = AprilTagCamera(method=args.method)
    chunks = range(math.ceil(args.frames / FRAMES_PER_TASK))
    tasks = [{"method": args.method, "blocks": args.blocks, "seed": args.seed, "chunk": k,
              "frames": min(FRAMES_PER_TASK, args.frames - k * FRAMES_PER_TASK)}
             for k in chunks]
    start = time.perf_counter()
    name = "apriltag" if args.method == "plane" else "apriltag-pnp"
    done = run_sweep(name, tasks, trial, args, timing=True)
    position = [v for r in done.results for v in r["position_mm"]]
    yaw = [v for r in done.results for v in r["yaw_deg"]]
    total = sum(r["samples"] for r in done.results)
    status = {k: float(np.median([r[k] for r in done.results]))
              for k in ("detect_ms_p50", "detect_ms_p95")}
    wall = time.perf_counter() - start
    pos, ang = np.array(position), np.array(yaw)
    result = {
        "setup": {"distance_m": 0.5, "width": camera.width, "height": camera.height,
                  "focal_length_px": camera.focal_length, "block_mm": 25.4,
                  "tag_black_square_mm": 25.4 * 0.8, "blur_px": camera.blur,
                  "noise": camera.noise, "quad_decimate": camera.quad_decimate,
                  "method": args.method, "frames": args.frames, "blocks": args.blocks,
                  "seed": args.seed},
        "position_p50_mm": float(np.percentile(pos, 50)),
        "position_p95_mm": float(np.percentile(pos, 95)),
        "position_max_mm": float(pos.max()),
        "yaw_p50_deg": float(np.percentile(ang, 50)),
        "yaw_p95_deg": float(np.percentile(ang, 95)),
        "yaw_max_deg": float(ang.max()),
        "detected": len(pos) / max(total, 1),
        "samples": total,
        "detect_ms_p50": status.get("detect_ms_p50", math.nan),
        "detect_ms_p95": status.get("detect_ms_p95", math.nan),
        "wall_s_per_frame": wall / (2 * args.frames),
        "targets": TARGETS,
    }
    print(f"\n{'metric':<18}{'measured':>10}{'target':>10}")
    for key in ("position_p50_mm", "position_p95_mm", "position_max_mm", "yaw_p50_deg",
                "yaw_p95_deg", "yaw_max_deg", "detected", "detect_ms_p50", "detect_ms_p95"):
        target = TARGETS.get(key)
        mark = "" if target is None else (
            ("<" if key != "detected" else ">=") + f"{target:g}")
        print(f"{key:<18}{result[key]:>10.3f}{mark:>10}")
    path = Path(args.results_dir) / f"{name}.json"
    path.write_text(json.dumps(result, indent=2) + "\n")
    print(f"wrote {path}")
    done.exit_if_interrupted()
    ok = all(result[k] < v for k, v in TARGETS.items() if k not in ("detected",
                                                                   "detect_ms_p50"))
    return 0 if ok and result["detected"] >= TARGETS["detected"] else 1


if __name__ == "__main__":
    sys.exit(main())
