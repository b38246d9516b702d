"""The robot controller's side of EGM, for testing without a robot: its own process
(`python -m hardware.egm.emulator CONFIG_JSON`), started by `primitives emulate`.

Every 4 ms (a controller's lowest EGM SampleRate: abb_libegm src/egm_common.cpp) it sends
an `EgmRobot` (seqno, tm, feedback and planned joints, feedback time, motor, MCI and RAPID
states) to the driver's address, reads the `EgmSensor` targets that come back, clamps them
into the model's joint limits (counted) and tracks them with a rate-limited first-order
servo at the IRB 140's rated speeds. The servo's joints are the robot: they are the
feedback, and they go to the world simulation (`world_port`) that moves the simulated arm.
The EGM session begins with the first valid target; after `comm_timeout` (about 1 s on a
controller, abb_libegm#104) without one, MCI goes to STOPPED and the servo holds.
Every target received is logged (`target_log` CSV: wall, seqno, tm, 6 joints in degrees);
a summary (counters, send periods) is written at exit (`summary`). Faults per direction and
state changes come from `hardware.faults`.
"""

from __future__ import annotations

import json
import math
import os
import select
import signal
import socket
import sys
import time

import numpy as np

from hardware.egm import protocol as p
from hardware.egm.bridge import parse_address, raise_priority
from hardware.faults import EgmStateFaults, Link, LinkFaults

PERIOD = 0.004


def _at(t_fault: float, t: float) -> bool:
    return t_fault >= 0 and t >= t_fault


def main(argv: list[str]) -> int:
    cfg = json.loads(argv[0])
    raise_priority()
    stop = []
    signal.signal(signal.SIGTERM, lambda *_: stop.append(1))
    signal.signal(signal.SIGINT, lambda *_: stop.append(1))
    faults = cfg.get("faults", {})
    seed = int(cfg.get("seed", 0))
    to_driver = Link(LinkFaults(**faults.get("egm_to_driver", {})), seed * 3 + 1)
    from_driver = Link(LinkFaults(**faults.get("egm_from_driver", {})), seed * 3 + 2)
    states = EgmStateFaults(**faults.get("egm_states", {}))
    kill_at = float(faults.get("kill_at", -1.0))
    driver = parse_address(cfg["egm_to"])
    world = ("127.0.0.1", int(cfg["world_port"])) if cfg.get("world_port") else None
    lower, upper = np.array(cfg["lower"]), np.array(cfg["upper"])
    rated, tau = np.array(cfg["rated"]), float(cfg.get("tau", 0.02))
    comm_timeout = float(cfg.get("comm_timeout", 1.0))
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.bind(("127.0.0.1", 0))
    sock.setblocking(False)
    q = np.array(cfg["q0"], float)
    target = q.copy()
    log = open(cfg["target_log"], "w") if cfg.get("target_log") else None  # noqa: SIM115
    if log:
        log.write("wall,seqno,tm,q1,q2,q3,q4,q5,q6\n")
    counts = dict(sent=0, targets=0, invalid=0, clamped=0)
    ppid, t0 = os.getppid(), time.monotonic()
    next_tick, last_tick, seqno = t0, math.nan, 0
    session_start, last_target = math.nan, math.nan
    mci_stopped_at = math.nan
    periods = []
    while not stop:
        now = time.monotonic()
        t = now - t0
        if _at(kill_at, t):
            os.kill(os.getpid(), signal.SIGKILL)
        wait = max(0.0, min(next_tick, to_driver.next_time() + t0) - now)
        ready, _, _ = select.select([sock], [], [], min(wait, 0.002))
        now = time.monotonic()
        t = now - t0
        if ready:
            while True:
                try:
                    data, _ = sock.recvfrom(65536)
                except BlockingIOError:
                    break
                from_driver.push(t, data)
        for data in from_driver.due(t):
            parsed = p.parse_sensor(data)
            if parsed is None:
                counts["invalid"] += 1
                continue
            s, tm, deg = parsed
            counts["targets"] += 1
            if log:
                log.write(f"{now:.6f},{s},{tm}," + ",".join(f"{x:.9f}" for x in deg) + "\n")
            rad = np.radians(deg)
            clamped = np.clip(rad, lower, upper)
            counts["clamped"] += int(np.any(clamped != rad))
            target, last_target = clamped, now
            if math.isnan(session_start):
                session_start = now
        if now >= next_tick:
            dt = PERIOD if math.isnan(last_tick) else now - last_tick
            if not math.isnan(last_tick):
                periods.append(dt)
            last_tick = now
            next_tick += PERIOD
            if next_tick < now:  # fell behind: no burst of catch-up messages
                next_tick = now + PERIOD
            motor = p.MOTORS_OFF if _at(states.motors_off_at, t) else p.MOTORS_ON
            rapid = p.RAPID_STOPPED if _at(states.rapid_stop_at, t) else p.RAPID_RUNNING
            timed_out = (not math.isnan(session_start) and now - last_target > comm_timeout)
            if timed_out and math.isnan(mci_stopped_at):
                mci_stopped_at = t
            mci = (p.MCI_STOPPED if _at(states.egm_stop_at, t) or not math.isnan(mci_stopped_at)
                   else p.MCI_RUNNING)
            moving = motor == p.MOTORS_ON and rapid == p.RAPID_RUNNING and mci == p.MCI_RUNNING
            if moving:
                gain = 1.0 - math.exp(-dt / tau)
                q = q + np.clip((target - q) * gain, -rated * dt, rated * dt)
            if _at(states.seq_reset_at, t) and not cfg.get("_reset_done"):
                cfg["_reset_done"], seqno = True, 0
            seqno += 1
            msg = p.robot_message(seqno, int(t * 1000), q, target, now, motor, mci, rapid)
            to_driver.push(t, msg)
            counts["sent"] += 1
            if world:
                try:
                    sock.sendto(json.dumps({"q": q.tolist()}).encode(), world)
                except OSError:
                    pass
        for data in to_driver.due(t):
            try:
                sock.sendto(data, driver)
            except OSError:
                pass
        if counts["sent"] % 50 == 0 and os.getppid() != ppid:
            break
    if log:
        log.close()
    if cfg.get("summary"):
        per = np.array(periods) if periods else np.array([math.nan])
        with open(cfg["summary"], "w") as f:
            json.dump({**counts, "send_period_p50": float(np.percentile(per, 50)),
                       "send_period_p99": float(np.percentile(per, 99)),
                       "mci_stopped_at": None if math.isnan(mci_stopped_at) else mci_stopped_at,
                       "faults_to_driver": to_driver.counts,
                       "faults_from_driver": from_driver.counts}, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
