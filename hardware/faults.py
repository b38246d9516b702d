"""Fault injection for the emulators, per direction of a link, from a YAML file
(`primitives emulate ... --faults FILE`), typed and checked like the scenario files:

```yaml
egm_to_driver:   {loss: 0.2, burst_length: 1, latency: 0.05, jitter: 0.0, reorder: 0.05,
                  reorder_delay: 0.02, duplicate: 0.0, garbage: 0.02, truncate: 0.0,
                  blackout: [5.0, 5.5]}     # EgmRobot, controller -> driver
egm_from_driver: {loss: 0.2}                # EgmSensor, driver -> controller
natnet:          {loss: 0.05}               # frames, Motive -> client
egm_states: {motors_off_at: 8.0, rapid_stop_at: -1, egm_stop_at: -1, seq_reset_at: -1}
kill_at: -1            # the EGM controller process dies (SIGKILL) at this time
natnet_tracking_lost: [6.0, 7.0]            # bodies flagged not tracked in this interval
```

Times are wall seconds since the emulator started; a negative time means never. `Link`
applies a `LinkFaults` to datagrams: each is lost (Gilbert bursts of mean `burst_length`
packets), replaced by random bytes (`garbage`), cut short (`truncate`), duplicated, or
delayed by `latency` + uniform(0, `jitter`) (+ `reorder_delay` for the `reorder` share);
nothing passes during `blackout`."""


import dataclasses as dc
import heapq

import numpy as np

from planning.value_checks import NON_NEGATIVE, PROBABILITY, Check, vector

INTERVAL = vector(0, 2, item=Check("a time", None))
BURST = Check("a mean burst length >= 1", lambda v: v >= 1)


@dc.dataclass
class LinkFaults:
    """Faults of one direction of one link (see the module's docstring)."""

    loss: float = 0.0
    burst_length: float = 1.0
    latency: float = 0.0
    jitter: float = 0.0
    reorder: float = 0.0
    reorder_delay: float = 0.02
    duplicate: float = 0.0
    garbage: float = 0.0
    truncate: float = 0.0
    blackout: list[float] = dc.field(default_factory=list)

    __checks__ = {"loss": PROBABILITY, "burst_length": BURST, "latency": NON_NEGATIVE,
                  "jitter": NON_NEGATIVE, "reorder": PROBABILITY,
                  "reorder_delay": NON_NEGATIVE, "duplicate": PROBABILITY,
                  "garbage": PROBABILITY, "truncate": PROBABILITY, "blackout": INTERVAL}


@dc.dataclass
class EgmStateFaults:
    """Controller state changes at a time (s; negative: never)."""

    motors_off_at: float = -1.0
    rapid_stop_at: float = -1.0
    egm_stop_at: float = -1.0
    seq_reset_at: float = -1.0


@dc.dataclass
class Faults:
    """Everything an emulator may do wrong."""

    egm_to_driver: LinkFaults = dc.field(default_factory=LinkFaults)
    egm_from_driver: LinkFaults = dc.field(default_factory=LinkFaults)
    natnet: LinkFaults = dc.field(default_factory=LinkFaults)
    egm_states: EgmStateFaults = dc.field(default_factory=EgmStateFaults)
    kill_at: float = -1.0
    natnet_tracking_lost: list[float] = dc.field(default_factory=list)

    __checks__ = {"natnet_tracking_lost": INTERVAL}


def in_interval(t: float, interval: list[float]) -> bool:
    return len(interval) == 2 and interval[0] <= t <= interval[1]


class Link:
    """Datagrams through `LinkFaults`: `push(t, data)` then `due(t)` returns what arrives
    by `t`, in arrival order. Random draws from a generator seeded by `seed`."""

    def __init__(self, faults: LinkFaults, seed: int):
        self.f = faults
        self.rng = np.random.default_rng(seed)
        self.queue: list[tuple[float, int, bytes]] = []
        self.n = 0
        self.bursting = False
        self.counts = dict(pushed=0, lost=0, garbage=0, truncated=0, duplicated=0,
                           reordered=0, blackout=0)

    def _lost(self) -> bool:
        f = self.f
        if f.loss <= 0:
            return False
        if f.burst_length <= 1:
            return self.rng.random() < f.loss
        # Gilbert model with stationary loss `loss` and mean burst `burst_length`.
        leave = 1.0 / f.burst_length
        enter = f.loss * leave / max(1e-9, 1.0 - f.loss)
        self.bursting = self.rng.random() < ((1 - leave) if self.bursting else enter)
        return self.bursting

    def push(self, t: float, data: bytes) -> None:
        f, self.counts["pushed"] = self.f, self.counts["pushed"] + 1
        if in_interval(t, f.blackout):
            self.counts["blackout"] += 1
            return
        if self._lost():
            self.counts["lost"] += 1
            return
        if f.garbage and self.rng.random() < f.garbage:
            data = self.rng.bytes(int(self.rng.integers(1, max(2, 2 * len(data)))))
            self.counts["garbage"] += 1
        elif f.truncate and self.rng.random() < f.truncate and len(data) > 1:
            data = data[:int(self.rng.integers(0, len(data)))]
            self.counts["truncated"] += 1
        copies = 2 if f.duplicate and self.rng.random() < f.duplicate else 1
        self.counts["duplicated"] += copies - 1
        for _ in range(copies):
            delay = f.latency + (self.rng.uniform(0, f.jitter) if f.jitter else 0.0)
            if f.reorder and self.rng.random() < f.reorder:
                delay += f.reorder_delay
                self.counts["reordered"] += 1
            self.n += 1
            heapq.heappush(self.queue, (t + delay, self.n, data))

    def due(self, t: float) -> list[bytes]:
        out = []
        while self.queue and self.queue[0][0] <= t:
            out.append(heapq.heappop(self.queue)[2])
        return out

    def next_time(self) -> float:
        return self.queue[0][0] if self.queue else float("inf")
