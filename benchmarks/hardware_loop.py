"""The hardware loop over the emulators: the straight pull as a simulated run, over EGM +
NatNet without faults, with faults (20% loss, 50 ms latency, 5% reordering, 2% garbage, in
every direction), and with the emulator killed mid-run.

    python benchmarks/hardware_loop.py [--seed N]

Reports the pulling error (how far short of the task's 0.15 m the hole was pulled, from the
true poses of the emulated world) beside the simulated run's, every target checked against
the joint limits and the speed bound (the emulator logs every target it received), the
bridge's reply period p50/p99 and the feedback-loss detection time. Writes
benchmarks/results/hardware_loop.json. `run_hil` is what the tests use too: every process
talks to 127.0.0.1 only, on free ports, and is killed (its process group) when done.
The four runs are tasks of `systems.sweep` ({run, seed}, 2 CPUs each on Ray: a run and its
emulator), resumable from benchmarks/results/hardware_loop.jsonl; one worker by default (the
reply periods are timings).
"""

import argparse
import json
import math
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from systems.sweep import add_sweep_arguments, run_sweep

REPO = Path(__file__).resolve().parents[1]
RUNS = ("simulated", "hil", "hil_faults", "kill", "apriltag")
RESULTS = REPO / "benchmarks" / "results"
FAULTS_20 = {"loss": 0.2, "latency": 0.05, "reorder": 0.05, "garbage": 0.02}
MARGIN_DEG, SPEED_FRACTION = 1.0, 0.25


def free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _env() -> dict:
    return dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(REPO), *filter(None, [os.environ.get("PYTHONPATH")])]))


def _cli(*args: str) -> list[str]:
    return [sys.executable, "-m", "systems.cli", *args]


def _stop(p: subprocess.Popen | None, sig=signal.SIGKILL, wait: float = 10.0) -> None:
    if p is None or p.poll() is not None:
        return
    try:
        os.killpg(p.pid, sig)
        p.wait(timeout=wait)
    except (ProcessLookupError, subprocess.TimeoutExpired):
        try:
            os.killpg(p.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        p.wait(timeout=10)


def write_hil_scenario(folder: Path, egm_port: int, natnet_port: int, base: str = "straight_pull",
                       startup_timeout: float = 20.0, feedback_timeout: float = 0.05) -> Path:
    path = folder / "hil.yaml"
    path.write_text(
        f"base: {REPO / 'scenarios' / (base + '-hil.yaml')}\n"
        f"arm_driver: {{listen: '127.0.0.1:{egm_port}', startup_timeout: {startup_timeout},\n"
        f"             feedback_timeout: {feedback_timeout},\n"
        f"             target_log: '{folder / 'bridge_targets.csv'}'}}\n"
        f"pose_source: {{command_port: {natnet_port}, startup_timeout: 10.0}}\n")
    return path


def run_hil(folder: Path, faults: dict | None = None, kill_after: float | None = None,
            seed: int = 0, base: str = "straight_pull", timeout: float = 240.0) -> dict:
    """Runs `<base>-hil` against `primitives emulate <base>` (with `faults`: a faults file's
    mapping); `kill_after`: SIGKILL the emulator this long after the bridge's first target.
    Returns the run's exit code, stderr, metrics, the emulator's result and both target
    logs."""
    folder.mkdir(parents=True, exist_ok=True)
    egm_port, natnet_port = free_udp_port(), free_udp_port()
    scenario = write_hil_scenario(folder, egm_port, natnet_port, base)
    emulate = ["emulate", base, "--egm-to", f"127.0.0.1:{egm_port}", "--natnet-port",
               str(natnet_port), "--duration", "300", "--output-dir", str(folder / "emu"),
               "--quiet", "--seed", str(seed)]
    if faults:
        import yaml

        (folder / "faults.yaml").write_text(yaml.safe_dump(faults))
        emulate += ["--faults", str(folder / "faults.yaml")]
    emu = run = None
    out: dict = {"folder": str(folder)}
    try:
        emu = subprocess.Popen(_cli(*emulate), env=_env(), cwd=REPO, start_new_session=True,
                               stdout=open(folder / "emulate.out", "w"),  # noqa: SIM115
                               stderr=open(folder / "emulate.err", "w"))  # noqa: SIM115
        run = subprocess.Popen(_cli("run", str(scenario), "--no-replay", "--quiet",
                                    "--output-dir", str(folder / "runs")),
                               env=_env(), cwd=REPO, start_new_session=True,
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        deadline = time.monotonic() + timeout
        if kill_after is not None:
            log = folder / "bridge_targets.csv"
            while time.monotonic() < deadline and run.poll() is None:
                rows = log.read_text().splitlines()[1:] if log.exists() else []
                if rows and time.monotonic() - float(rows[0].split(",")[0]) > kill_after:
                    out["killed_at"] = time.monotonic()
                    _stop(emu)
                    break
                time.sleep(0.05)
        stdout, stderr = run.communicate(timeout=max(1.0, deadline - time.monotonic()))
        out.update(exit_code=run.returncode, stdout=stdout, stderr=stderr)
        runs = sorted((folder / "runs").glob("*/metrics.json"))
        out["metrics"] = json.loads(runs[-1].read_text()) if runs else None
        _stop(emu, signal.SIGINT, wait=30.0)
        emus = sorted((folder / "emu").glob("*"))
        if emus:
            e = emus[-1]
            out["emulator"] = (json.loads((e / "emulator.json").read_text())
                               if (e / "emulator.json").exists() else None)
            out["egm"] = (json.loads((e / "egm.json").read_text())
                          if (e / "egm.json").exists() else None)
            out["emulator_targets"] = str(e / "targets.csv")
        out["bridge_targets"] = str(folder / "bridge_targets.csv")
    finally:
        _stop(run)
        _stop(emu)
    return out


def arm_limits() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Lower and upper joint limits and rated speeds of the model (rad, rad/s)."""
    from pydrake.multibody.parsing import Parser
    from pydrake.multibody.plant import MultibodyPlant

    from systems.models import configure_parser

    plant = MultibodyPlant(0.0)
    configure_parser(Parser(plant)).AddModels(str(REPO / "models/abb_irb140/abb_irb140.sdf"))
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("base_link"))
    plant.Finalize()
    return (plant.GetPositionLowerLimits(), plant.GetPositionUpperLimits(),
            plant.GetVelocityUpperLimits())


def check_targets(csv: str) -> dict:
    """Targets outside the limits (minus the margin) and steps over the speed bound, from
    a target log (wall, seqno, tm, 6 joints in degrees), in the order they were sent."""
    lower, upper, rated = arm_limits()
    lo, hi = np.degrees(lower) + MARGIN_DEG, np.degrees(upper) - MARGIN_DEG
    v_max = np.degrees(rated) * SPEED_FRACTION
    data = np.loadtxt(csv, delimiter=",", skiprows=1, ndmin=2)
    if len(data) == 0:
        return {"targets": 0, "outside_limits": 0, "over_speed": 0}
    data = data[np.argsort(data[:, 1], kind="stable")]
    _, unique = np.unique(data[:, 1], return_index=True)
    data = data[unique]
    q, tm = data[:, 3:9], data[:, 2]
    outside = int(np.sum(np.any((q < lo - 1e-9) | (q > hi + 1e-9), axis=1)))
    dt = np.diff(tm) / 1000.0
    steps = np.abs(np.diff(q, axis=0))
    over = int(np.sum(np.any(steps > v_max * dt[:, None] + 1e-9, axis=1)))
    return {"targets": int(len(q)), "outside_limits": outside, "over_speed": over,
            "max_speed_ratio": float(np.max(steps / np.maximum(v_max * dt[:, None], 1e-12)))
            if len(steps) else 0.0}


def send_periods(csv: str) -> dict:
    wall = np.loadtxt(csv, delimiter=",", skiprows=1, ndmin=2)[:, 0]
    p = np.diff(wall) * 1000.0
    return {"p50_ms": float(np.percentile(p, 50)), "p99_ms": float(np.percentile(p, 99)),
            "max_ms": float(np.max(p)), "count": int(len(p))}


P_BH = np.array([0.03145, 0.019, 0.0])  # hole_0 in the rectangle (its SDF)


def pull_error(initial: np.ndarray, final: np.ndarray, distance: float = 0.15,
               direction_deg: float = 90.0) -> float:
    """How far short of `distance` (m) hole_0 was pulled along the task's direction, from
    4x4 body poses."""
    u = np.array([math.cos(math.radians(direction_deg)), math.sin(math.radians(direction_deg))])
    h0 = (np.asarray(initial) @ np.append(P_BH, 1.0))[:2]
    h1 = (np.asarray(final) @ np.append(P_BH, 1.0))[:2]
    return abs(distance - float((h1 - h0) @ u))


def hil_summary(result: dict) -> dict:
    m = result.get("metrics") or {}
    emu = result.get("emulator") or {}
    body = emu.get("bodies", {}).get("rectangle")
    s = {"exit_code": result.get("exit_code"), "stop_reason": m.get("stop_reason"),
         "abb_status": m.get("devices", {}).get("abb.egm"),
         "pose_source": m.get("devices", {}).get("pose_source"),
         "emulator_targets": check_targets(result["emulator_targets"])
         if Path(result.get("emulator_targets", "")).is_file() else None,
         "bridge_targets": check_targets(result["bridge_targets"])
         if Path(result["bridge_targets"]).is_file() else None,
         "bridge_send_period": send_periods(result["bridge_targets"])
         if Path(result["bridge_targets"]).is_file() else None,
         "egm_emulator": result.get("egm"),
         # Achieved real-time rates: of the emulated world and of the run's Diagram.
         "realtime_rate": {"world": emu.get("realtime_rate"), "diagram": (
             m["simulated_time"] / m["wall_time"] if m.get("wall_time") else None)}}
    if body:
        s["final_pose"] = {k: body["final_pose"][k] for k in ("x", "y", "yaw_deg")}
        s["pull_error_m"] = pull_error(body["initial_pose"]["X"], body["final_pose"]["X"])
    return s


def simulated_reference(folder: Path) -> dict:
    subprocess.run(_cli("run", "straight_pull", "--no-replay", "--quiet", "--output-dir",
                        str(folder)), env=_env(), cwd=REPO, check=True, timeout=300,
                   capture_output=True)
    m = json.loads(sorted(folder.glob("*/metrics.json"))[-1].read_text())
    pose = m["bodies"]["rectangle"]["final_pose"]
    return {"final_pose": {k: pose[k] for k in ("x", "y", "yaw_deg")},
            "pull_error_m": abs(0.15 - m["task"]["hole_displacement_along_pull"])}


def trial(task: dict, stop=None) -> dict:
    """The sweep's trial: one of RUNS, in a temporary folder, summarised."""
    seed = task["seed"]
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp) / task["run"]
        if task["run"] == "simulated":
            return simulated_reference(folder)
        if task["run"] == "hil":
            return hil_summary(run_hil(folder, seed=seed))
        if task["run"] == "hil_faults":
            return hil_summary(run_hil(folder, seed=seed, faults={
                "egm_to_driver": FAULTS_20, "egm_from_driver": FAULTS_20, "natnet": FAULTS_20}))
        if task["run"] == "apriltag":
            return apriltag_summary(seed)
        return hil_summary(run_hil(folder, kill_after=3.0, seed=seed))


def apriltag_summary(seed: int, frames: int = 20) -> dict:
    """The AprilTag camera's errors on rendered frames at 0.5 m (benchmarks/apriltag.py has
    the full measurement): position p50/p95 in mm, yaw p50/p95 in degrees, detection rate."""
    from benchmarks.apriltag import trial as apriltag_trial

    r = apriltag_trial({"method": "plane", "blocks": 12, "seed": seed, "chunk": 0,
                        "frames": frames})
    pos, yaw = np.array(r["position_mm"]), np.array(r["yaw_deg"])
    return {"frames": frames, "position_mm_p50": float(np.percentile(pos, 50)),
            "position_mm_p95": float(np.percentile(pos, 95)),
            "yaw_deg_p50": float(np.percentile(yaw, 50)),
            "yaw_deg_p95": float(np.percentile(yaw, 95)),
            "detected": len(pos) / max(r["samples"], 1)}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=0)
    add_sweep_arguments(parser, timing=True, results_dir=RESULTS)
    args = parser.parse_args(argv)
    out = {"machine": f"{os.cpu_count()} cores", "seed": args.seed}
    done = run_sweep("hardware_loop", [{"run": r, "seed": args.seed} for r in RUNS], trial, args,
                     cpus_per_task=2, timing=True, unit="run")
    out.update({t["run"]: r for t, r in done.pairs})
    if len(done.results) < len(RUNS):
        done.exit_if_interrupted()
        return 1
    status = out["kill"]["abb_status"] or {}
    out["feedback_loss_detection_s"] = (
        None if status.get("detection_delay") is None else 0.05 + status["detection_delay"])
    sim = out["simulated"]["pull_error_m"]
    out["targets"] = {
        "0 targets outside limits/speed under faults": out["hil_faults"]["emulator_targets"],
        "final error within 1.5x simulated": {
            "hil": out["hil"].get("pull_error_m"), "hil_faults":
            out["hil_faults"].get("pull_error_m"), "limit": 1.5 * sim,
            "met": max(out["hil"].get("pull_error_m") or math.inf,
                       out["hil_faults"].get("pull_error_m") or math.inf) <= 1.5 * sim},
        "AprilTag at 0.5 m: position p95 < 1 mm, yaw p95 < 0.5 deg, >= 99% detected":
            out["apriltag"],
        "feedback loss detected within timeout + 10 ms": out["feedback_loss_detection_s"],
        "reply period p99 <= 8 ms (no faults; with faults gaps are lost messages)": {
            "hil": out["hil"]["bridge_send_period"],
            "hil_faults": out["hil_faults"]["bridge_send_period"]},
    }
    args.results_dir.mkdir(parents=True, exist_ok=True)
    (args.results_dir / "hardware_loop.json").write_text(json.dumps(out, indent=2) + "\n")
    print(json.dumps(out["targets"], indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
