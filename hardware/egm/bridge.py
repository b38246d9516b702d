"""The EGM bridge: its own process (`python -m hardware.egm.bridge CONFIG_JSON`), because
a Python thread next to a Drake simulation misses its 4 ms deadline by 100 ms under load.

It binds the UDP socket the robot controller sends `EgmRobot` messages to, answers each
with an `EgmSensor` joint target (to the sender's address) made safe by `SafetyFilter`,
and talks to the Diagram (`hardware.egm.driver.EgmArm`) over two localhost UDP sockets:
the Diagram sends `{"q": [6 rad]}` commands to the bridge's control port, the bridge
sends JSON status datagrams (measured joints, states, counters) to the Diagram's port.

States: `waiting` (no valid message with good states yet; replies hold the measured
position), `running` (replies track the commands), `stopped` (latched on feedback older
than `feedback_timeout`, motors off, EGM or RAPID stopped, a sequence reset: replies hold
the measured position; a new run re-arms). Every datagram that does not parse or whose
content is invalid is counted (`rejected`), older or repeated sequence numbers are dropped
(`stale`), gaps are counted (`lost`). The bridge exits when its parent dies or says stop.
"""

from __future__ import annotations

import json
import math
import os
import select
import socket
import sys
import time
from collections import deque

import numpy as np

from hardware.egm.protocol import parse_robot, sensor_message
from hardware.egm.safety import SafetyFilter, states_ok

# A sequence number this far below the last one is a controller restart, not a reorder.
SEQUENCE_RESET_WINDOW = 100
STATUS_PERIOD = 0.02


def parse_address(text: str) -> tuple[str, int]:
    """('host', port) of 'host:port'; ValueError if malformed."""
    host, sep, port = text.rpartition(":")
    if not sep or not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise ValueError(f"expected HOST:PORT, got '{text}'")
    return host, int(port)


def raise_priority() -> str:
    """Asks for real-time scheduling (SCHED_FIFO 10), else a nicer nice, for a 250 Hz loop
    on a loaded machine; returns what was granted ('fifo', 'nice' or 'normal')."""
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(10))
        return "fifo"
    except (OSError, AttributeError):
        pass
    try:
        os.setpriority(os.PRIO_PROCESS, 0, -10)
        return "nice"
    except OSError:
        return "normal"


class Bridge:
    def __init__(self, cfg: dict):
        self.cfg = cfg
        self.ppid = os.getppid()
        self.reply_to = ("127.0.0.1", int(cfg["status_port"]))
        self.ctl = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.ctl.bind(("127.0.0.1", 0))
        self.ctl.setblocking(False)
        self.robot = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.robot.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 16)
        self.robot.bind(parse_address(cfg["listen"]))
        self.robot.setblocking(False)
        self.filter = SafetyFilter(np.array(cfg["lo"]), np.array(cfg["hi"]),
                                   np.array(cfg["v_max"]), float(cfg["dt_cap"]))
        self.timeout = float(cfg["feedback_timeout"])
        self.state, self.reason = "waiting", ""
        self.command: np.ndarray | None = None
        self.command_time = math.nan
        self.measured: np.ndarray | None = None
        self.velocity = np.zeros(6)
        self.feedback_time = math.nan  # monotonic time of the last valid, newer message
        self.robot_clock = math.nan
        self.last_seqno: int | None = None
        self.states = (0, 0, 0)
        self.counts = dict(received=0, rejected=0, stale=0, lost=0, sent=0, commands=0,
                           bad_commands=0)
        self.detection_delay = math.nan
        self.stopped_at = math.nan
        self.last_reject = ""
        self.periods: deque[float] = deque(maxlen=20000)
        self.last_send = math.nan
        self.t0 = time.monotonic()
        self.seqno = 0
        self.scheduling = raise_priority() if cfg.get("realtime", True) else "normal"
        self.log = open(cfg["target_log"], "w") if cfg.get("target_log") else None  # noqa: SIM115
        if self.log:
            self.log.write("wall,seqno,tm,q1,q2,q3,q4,q5,q6\n")

    # -- the Diagram's side
    def drain_commands(self) -> bool:
        while True:
            try:
                data = self.ctl.recv(4096)
            except BlockingIOError:
                return True
            try:
                msg = json.loads(data)
            except ValueError:
                self.counts["bad_commands"] += 1
                continue
            if msg.get("stop"):
                return False
            q = np.array(msg.get("q", []), float) if isinstance(msg.get("q"), list) else None
            if q is None or q.shape != (6,) or not np.all(np.isfinite(q)):
                self.counts["bad_commands"] += 1
                continue
            self.command, self.command_time = q, time.monotonic()
            self.counts["commands"] += 1

    def status(self, now: float) -> None:
        msg = {
            "state": self.state, "reason": self.reason, "wall": now,
            "q": None if self.measured is None else self.measured.tolist(),
            "v": self.velocity.tolist(),
            "motor": self.states[0], "mci": self.states[1], "rapid": self.states[2],
            "feedback_time": self.feedback_time, "detection_delay": self.detection_delay,
            "stopped_at": self.stopped_at, "last_reject": self.last_reject,
            "scheduling": self.scheduling,
            **self.counts,
        }
        if self.periods:
            p = np.array(self.periods)
            msg["send_period_p50"], msg["send_period_p99"] = (
                float(np.percentile(p, 50)), float(np.percentile(p, 99)))
        self.ctl.sendto(json.dumps(msg).encode(), self.reply_to)

    def stop(self, reason: str, now: float) -> None:
        if self.state != "stopped":
            self.state, self.reason, self.stopped_at = "stopped", reason, now

    # -- the robot's side
    def drain_robot(self, now: float) -> None:
        newest, sender = None, None
        while True:
            try:
                data, addr = self.robot.recvfrom(65536)
            except BlockingIOError:
                break
            except OSError:
                continue
            self.counts["received"] += 1
            state, why = parse_robot(data)
            if state is None:
                self.counts["rejected"] += 1
                self.last_reject = why
                continue
            if self.last_seqno is not None and state.seqno <= self.last_seqno:
                if self.last_seqno - state.seqno > SEQUENCE_RESET_WINDOW:
                    self.stop(f"sequence reset ({self.last_seqno} -> {state.seqno})", now)
                    self.last_seqno = state.seqno
                    newest, sender = state, addr
                else:
                    self.counts["stale"] += 1
                continue
            if self.last_seqno is not None and state.seqno > self.last_seqno + 1:
                self.counts["lost"] += state.seqno - self.last_seqno - 1
            self.last_seqno = state.seqno
            newest, sender = state, addr
        if newest is not None:
            self.on_feedback(newest, sender, now)

    def on_feedback(self, state, sender, now: float) -> None:
        if self.measured is not None:
            dt = (state.time - self.robot_clock if math.isfinite(state.time)
                  and math.isfinite(self.robot_clock) else now - self.feedback_time)
            if 1e-4 < dt < 0.2:
                self.velocity = 0.5 * self.velocity + 0.5 * (state.joints - self.measured) / dt
        self.measured, self.robot_clock, self.feedback_time = state.joints, state.time, now
        self.states = (state.motor, state.mci, state.rapid)
        bad = states_ok(*self.states)
        if self.state == "waiting" and not bad:
            self.state, self.reason = "running", ""
        elif self.state == "waiting":
            self.reason = bad
        elif self.state == "running" and bad:
            self.stop(bad, now)
        wanted = self.command if (self.state == "running" and self.command is not None) \
            else state.joints
        tm = int((now - self.t0) * 1000.0)
        # The speed bound uses the real time between sends; the millisecond stamp `tm`
        # the robot sees is truncated, so one millisecond is taken off to keep the bound
        # checkable from the robot's side too.
        send_time = (tm - 1) / 1000.0
        if self.filter.last is None:
            q = self.filter.first(state.joints, send_time)
            v = np.zeros(6)
        else:
            last = self.filter.last
            last_t = self.filter.last_time
            q = self.filter.step(wanted, state.joints, send_time)
            v = (q - last) / max(send_time - last_t, 1e-3)
        self.seqno += 1
        try:
            self.robot.sendto(sensor_message(self.seqno, tm, q, v), sender)
        except (OSError, ValueError):
            return
        self.counts["sent"] += 1
        if math.isfinite(self.last_send):
            self.periods.append(now - self.last_send)
        self.last_send = now
        if self.log:
            self.log.write(f"{now:.6f},{self.seqno},{tm}," +
                           ",".join(f"{x:.9f}" for x in np.degrees(q)) + "\n")

    def run(self) -> None:
        self.ctl.sendto(json.dumps({"hello": self.ctl.getsockname()[1]}).encode(), self.reply_to)
        last_status = last_parent_check = 0.0
        while True:
            now = time.monotonic()
            if self.state == "running":
                wait = self.feedback_time + self.timeout - now
            else:
                wait = STATUS_PERIOD
            wait = min(max(wait, 0.0), STATUS_PERIOD)
            ready, _, _ = select.select([self.robot, self.ctl], [], [], wait)
            now = time.monotonic()
            if self.ctl in ready and not self.drain_commands():
                break
            sent = self.counts["sent"]
            if self.robot in ready:
                self.drain_robot(now)
            if self.state == "running" and now - self.feedback_time > self.timeout:
                self.detection_delay = now - self.feedback_time - self.timeout
                self.stop(f"feedback lost: no valid EgmRobot for {self.timeout * 1000:.0f} ms",
                          now)
                self.status(now)
            if self.counts["sent"] != sent or now - last_status > STATUS_PERIOD:
                self.status(now)
                last_status = now
            if now - last_parent_check > 0.2:
                last_parent_check = now
                if os.getppid() != self.ppid:
                    break
        if self.log:
            self.log.close()


def main(argv: list[str]) -> int:
    cfg = json.loads(argv[0])
    try:
        bridge = Bridge(cfg)
    except OSError as e:
        sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        sock.sendto(json.dumps({"error": f"cannot bind udp {cfg['listen']}: "
                                         f"{e.strerror or e}"}).encode(),
                    ("127.0.0.1", int(cfg["status_port"])))
        return 3
    try:
        bridge.run()
    except KeyboardInterrupt:
        pass
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
