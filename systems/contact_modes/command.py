"""`primitives modes SCENE.yaml`: contact modes of a scene (thesis chapter 4).

`add_arguments` and `run` are the subcommand's parser and body; the scene files are
`systems.contact_modes.scene_files`, the replay `systems.contact_modes.replay`.
"""

import argparse
import json
import time
from pathlib import Path

from planning.contact_modes import (
    brute_force_cs_modes,
    brute_force_modes,
    enumerate_cs_modes,
    enumerate_modes,
)
from systems.contact_modes.replay import write_replay
from systems.contact_modes.scene_files import load_scene, resolve_scene_path, scene_rows
from systems.errors import ScenarioError
from systems.run_folder import check_output_dir

METHODS = ("partial", "zonotope", "brute-force")
HELP = "enumerate the contact modes of a scene (thesis ch. 4)"
DESCRIPTION = ("Enumerate the cs-modes and ss-modes of a contact scene file (see "
               "scenarios/contact_modes/). Exits with 2 and a one-line message on a bad scene.")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Adds the `modes` subcommand's arguments to ``parser``."""
    parser.add_argument("scene", help="scene file, or the name of one in scenarios/contact_modes/")
    parser.add_argument("--method", choices=METHODS, default="partial",
                        help="ss-mode enumeration: partial arrangement (default), zonotope, or "
                        "brute force (one LP per sign vector; small scenes only)")
    parser.add_argument("--tangent-planes", type=int, default=None, metavar="K",
                        help="tangent planes per contact (overrides the scene's tangent_planes)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--show", action="store_true",
                        help="write runs/<time>-modes-<scene>/replay.html stepping through modes")
    parser.add_argument("--output-dir", type=Path, default=Path("runs"),
                        help="folder for the --show run folder (default: runs)")


def run(args: argparse.Namespace) -> int:
    """Runs `primitives modes`; 0 on success. A bad scene raises ScenarioError (exit 2)."""
    seconds = {}
    t = time.perf_counter()
    path = resolve_scene_path(args.scene)
    scene = load_scene(path)
    if args.show:
        check_output_dir(args.output_dir)
    seconds["load"] = time.perf_counter() - t
    t = time.perf_counter()
    built = scene_rows(scene, path, args.tangent_planes)
    seconds["rows"] = time.perf_counter() - t
    rows = built.rows
    try:
        t = time.perf_counter()
        cs = (brute_force_cs_modes(rows) if args.method == "brute-force"
              else enumerate_cs_modes(rows))
        seconds["cs_modes"] = time.perf_counter() - t
        t = time.perf_counter()
        lattice = brute_force_modes(rows) if args.method == "brute-force" else enumerate_modes(
            rows, method=args.method)
        seconds["modes"] = time.perf_counter() - t
    except ValueError as e:  # rows the enumerators reject
        raise ScenarioError(f"{path}: {' '.join(str(e).split())}") from None
    out = {"scene": scene.name, "method": args.method, "dimension": rows.dimension,
           "contacts": rows.n_contacts, "tangent_planes": rows.tangent_planes,
           "cs_modes": len(cs), "modes": len(lattice), "mode_list": lattice.mode_list(),
           "seconds": seconds}
    if args.show:
        t = time.perf_counter()
        out["replay"] = str(write_replay(built, lattice, args.output_dir, scene.name))
        seconds["show"] = time.perf_counter() - t
    if args.json:
        print(json.dumps(out))
    else:
        print(f"{scene.name}: d = {rows.dimension}, {rows.n_contacts} contacts, "
              f"{len(cs)} cs-modes ({seconds['cs_modes'] * 1e3:.2f} ms), {len(lattice)} modes "
              f"({seconds['modes'] * 1e3:.2f} ms, {args.method})")
        if "replay" in out:
            print(f"replay: {out['replay']}")
    return 0


