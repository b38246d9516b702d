"""Reads the animation back out of a Meshcat static HTML replay (test helper)."""

from __future__ import annotations

import base64
import re

import msgpack

_COMMAND = re.compile(r'fetch\("data:application/octet-binary;base64,([A-Za-z0-9+/=]+)"\)')


def commands(html: str) -> list[dict]:
    """Every msgpack command the replay page sends to its viewer."""
    return [msgpack.unpackb(base64.b64decode(m), raw=False) for m in _COMMAND.findall(html)]


def position_tracks(html: str) -> dict[str, list[tuple[float, list[float]]]]:
    """Scene path -> [(frame, position)] of every animated `.position` track."""
    tracks = {}
    for command in commands(html):
        if command.get("type") != "set_animation":
            continue
        for animation in command["animations"]:
            for track in animation["clip"]["tracks"]:
                if track["name"] == ".position":
                    keys = [(k["time"], list(k["value"])) for k in track["keys"]]
                    tracks[animation["path"]] = keys
    return tracks
