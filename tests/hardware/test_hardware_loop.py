"""The straight pull over the emulators (EGM + NatNet on 127.0.0.1, free ports), without and
with faults, the emulator killed mid-run, and a start without a robot. Each test bounds its
processes' time and kills their process groups when done."""

import os
import subprocess
import sys

import pytest

from benchmarks.hardware_loop import (
    FAULTS_20,
    REPO,
    _env,
    free_udp_port,
    hil_summary,
    run_hil,
    write_hil_scenario,
)

# The simulated straight pull (scenarios/straight_pull.yaml) ends the rectangle here.
SIMULATED_FINAL = (0.5292, 0.1803, 54.56)


def check_like_simulated(summary: dict) -> None:
    assert summary["exit_code"] == 0, summary
    assert summary["stop_reason"] == "task done", summary
    x, y, yaw = (summary["final_pose"][k] for k in ("x", "y", "yaw_deg"))
    # On a failure the message carries the whole summary, the achieved real-time rates of
    # the emulated world and of the run's Diagram included: the one failure seen (yaw 40.3
    # deg) came while two 30-minute benchmark trials ran beside the suite; six runs beside
    # two nice'd jobs ended at 54.44-54.60 deg.
    assert abs(x - SIMULATED_FINAL[0]) < 0.01 and abs(y - SIMULATED_FINAL[1]) < 0.01, summary
    assert abs(yaw - SIMULATED_FINAL[2]) < 8.0, summary
    targets = summary["emulator_targets"]
    assert targets["targets"] > 500
    assert targets["outside_limits"] == 0 and targets["over_speed"] == 0, targets
    bridge = summary["bridge_targets"]
    assert bridge["outside_limits"] == 0 and bridge["over_speed"] == 0, bridge


@pytest.mark.slow
def test_straight_pull_over_the_emulators(tmp_path):
    result = run_hil(tmp_path)
    summary = hil_summary(result)
    check_like_simulated(summary)
    # The run's own record is judged on the measured poses (its plant is only a picture),
    # and they agree with the emulated world's true final pose.
    metrics = result["metrics"]
    assert metrics["pose_basis"].startswith("measured")
    run_final = metrics["bodies"]["rectangle"]["final_pose"]
    assert abs(run_final["x"] - summary["final_pose"]["x"]) < 0.003
    assert abs(run_final["y"] - summary["final_pose"]["y"]) < 0.003
    assert summary["abb_status"]["rejected"] == 0
    assert summary["pose_source"]["frames"] > 100


@pytest.mark.slow
def test_straight_pull_under_faults(tmp_path):
    faults = {"egm_to_driver": FAULTS_20, "egm_from_driver": FAULTS_20, "natnet": FAULTS_20}
    summary = hil_summary(run_hil(tmp_path, faults=faults, seed=1))
    check_like_simulated(summary)
    status = summary["abb_status"]
    assert status["rejected"] > 0 and status["lost"] > 0  # garbage and loss were seen
    assert summary["pose_source"]["malformed"] > 0


@pytest.mark.slow
def test_killing_the_emulator_stops_the_run_and_writes_it(tmp_path):
    result = run_hil(tmp_path, kill_after=3.0)
    summary = hil_summary(result)
    assert summary["exit_code"] == 0, result["stderr"][-2000:]
    assert "feedback lost" in summary["stop_reason"]
    status = summary["abb_status"]
    # Detected within two feedback timeouts of the last feedback.
    assert status["detection_delay"] is not None and status["detection_delay"] < 0.05
    assert result["metrics"]["task"]["completed"] is False


def test_no_robot_exits_2_with_one_line(tmp_path):
    scenario = write_hil_scenario(tmp_path, free_udp_port(), free_udp_port(),
                                  startup_timeout=1.0)
    p = subprocess.run([sys.executable, "-m", "systems.cli", "run", str(scenario),
                        "--no-replay", "--quiet", "--output-dir", str(tmp_path / "runs")],
                       env=_env(), cwd=REPO, capture_output=True, text=True, timeout=120,
                       start_new_session=True)
    assert p.returncode == 2, p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and "no EgmRobot" in lines[0] and "127.0.0.1:" in lines[0], lines
    assert not (tmp_path / "runs").exists() or not any((tmp_path / "runs").iterdir())


def test_bad_faults_file_exits_2_with_its_line(tmp_path):
    faults = tmp_path / "faults.yaml"
    faults.write_text("egm_to_driver:\n  loss: 1.5\n")
    p = subprocess.run([sys.executable, "-m", "systems.cli", "emulate", "straight_pull",
                        "--faults", str(faults), "--duration", "1"], env=_env(), cwd=REPO,
                       capture_output=True, text=True, timeout=120, start_new_session=True)
    assert p.returncode == 2
    line = p.stderr.strip()
    assert f"{faults}:2: egm_to_driver.loss: expected a probability" in line, line
    assert os.linesep not in line
