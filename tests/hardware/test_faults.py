"""The fault link: loss, bursts, latency, reordering, duplicates, garbage, blackout."""

import numpy as np

from hardware.faults import Link, LinkFaults


def run(faults: LinkFaults, n: int = 5000, seed: int = 0):
    link, got = Link(faults, seed), []
    for k in range(n):
        t = k * 0.004
        link.push(t, k.to_bytes(4, "little"))
        got += [(t, d) for d in link.due(t)]
    got += [(1e9, d) for d in link.due(1e9)]
    return link, got


def test_no_faults_passes_everything_in_order():
    _, got = run(LinkFaults())
    assert [int.from_bytes(d, "little") for _, d in got] == list(range(5000))


def test_loss_bursts_latency_and_reordering():
    link, got = run(LinkFaults(loss=0.2, burst_length=4))
    assert 0.15 < link.counts["lost"] / 5000 < 0.25
    link, got = run(LinkFaults(latency=0.05, reorder=0.05))
    seq = [int.from_bytes(d, "little") for _, d in got]
    assert sorted(seq) == list(range(5000)) and seq != sorted(seq)
    link, got = run(LinkFaults(duplicate=0.1, garbage=0.02, blackout=[1.0, 2.0]))
    assert link.counts["duplicated"] > 0 and link.counts["garbage"] > 0
    assert link.counts["blackout"] == 250 or abs(link.counts["blackout"] - 250) <= 1
    assert np.isfinite(link.next_time()) or not link.queue
