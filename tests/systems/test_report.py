"""`primitives report`: builds from a results folder with benchmarks missing, plays offline,
and renders in headless Chromium (tables, plots, a Meshcat replay, no JavaScript errors)."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from systems.paths import BENCHMARKS_DIR, REPO
from systems.report import build_report

RESULTS = BENCHMARKS_DIR / "results"


def _partial_results(tmp: Path) -> Path:
    """A results folder with only Table 4.1, Table 3.2 and Figure 5-2."""
    folder = tmp / "results"
    folder.mkdir()
    for name in ("contact_modes.json", "rearrangement-ils.json", "primitives_3d.json"):
        shutil.copy(RESULTS / name, folder / name)
    return folder


def test_report_says_which_tables_are_missing(tmp_path: Path):
    page = build_report(_partial_results(tmp_path), tmp_path / "report", tmp_path / "runs")
    text = page.read_text()
    for missing in ("pulling_bounds.json", "pulling_experiment.json",
                    "rearrangement-egreedy.json", "closed-loop.json", "primitives_2d.json"):
        assert f"Missing: no results in {missing}" in text
    assert "Table 4.1" in text and "Box-3" in text and "box1_point_x" in text
    assert "Rows below the thesis" in text
    assert "data:image/png;base64," in text
    assert "No replays under" in text
    # offline: no script, nothing fetched from elsewhere
    assert "<script" not in text
    assert not re.search(r'(src|href)="(https?:)?//', text)


def test_report_of_all_current_results(tmp_path: Path):
    runs = tmp_path / "runs" / "20260101-000000-x"
    runs.mkdir(parents=True)
    (runs / "replay.html").write_text("<html></html>")
    text = build_report(RESULTS, tmp_path / "report", tmp_path / "runs").read_text()
    assert "Missing: no results" not in text
    for title in ("Table 2.1", "Section 2.6.2", "Table 3.2", "Table 3.3", "Table 3.4",
                  "Table 4.1", "Figure 5-2", "5.6.3-5.6.5"):
        assert title in text
    assert text.count("data:image/png;base64,") >= 6
    assert 'href="../runs/20260101-000000-x/replay.html"' in text


def test_report_command(tmp_path: Path):
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    out = subprocess.run([sys.executable, "-m", "systems.cli", "report", "--output",
                          str(tmp_path / "r"), "--results", str(_partial_results(tmp_path))],
                         cwd=tmp_path, env=env, capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert (tmp_path / "r" / "index.html").is_file()


# ---------------------------------------------------------------------- in a real browser

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
needs_chromium = pytest.mark.skipif(
    CHROMIUM is None, reason="Debian's chromium is not installed (apt-get install chromium; "
                             ".ci/run installs it)")
JS_ERROR = re.compile(r"CONSOLE[^\]]*\] \"(Uncaught|[A-Za-z]*Error\b)")


def render(url: str, out: Path, size: tuple[int, int] = (1280, 800)) -> tuple[np.ndarray, str]:
    """A screenshot of `url` in headless Chromium (SwiftShader WebGL) and its console log.
    Software WebGL on a loaded 2-core machine once took over 120 s for the replay: 300 s."""
    profile = out.parent / f"profile-{out.stem}"
    profile.mkdir()
    cmd = [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
           "--no-first-run", "--disable-background-networking", "--disable-component-update",
           "--disable-sync", "--enable-unsafe-swiftshader", f"--user-data-dir={profile}",
           f"--window-size={size[0]},{size[1]}", "--virtual-time-budget=8000",
           "--enable-logging=stderr", "--v=0", f"--screenshot={out}", url]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300,
                          stdin=subprocess.DEVNULL)
    assert out.is_file(), proc.stderr[-2000:]
    import matplotlib.image

    return matplotlib.image.imread(str(out))[..., :3], proc.stderr


def js_errors(log: str) -> list[str]:
    return [line for line in log.splitlines() if JS_ERROR.search(line)]


def color_pixels(image: np.ndarray, hex_color: str, tol: float = 0.02) -> int:
    rgb = np.array([int(hex_color[i:i + 2], 16) / 255 for i in (1, 3, 5)])
    return int(np.sum(np.all(np.abs(image - rgb) < tol, axis=-1)))


@needs_chromium
def test_the_error_check_sees_a_javascript_error(tmp_path: Path):
    page = tmp_path / "bad.html"
    page.write_text("<html><body><p>x</p><script>throw new Error('kaboom');</script></body>"
                    "</html>")
    _, log = render(page.as_uri(), tmp_path / "bad.png", (400, 300))
    assert any("kaboom" in line for line in js_errors(log))


@needs_chromium
@pytest.mark.slow
def test_report_and_replay_render_in_chromium(tmp_path: Path):
    runs = tmp_path / "runs"
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    made = subprocess.run([sys.executable, "-m", "systems.cli", "modes", "box1", "--show",
                           "--output-dir", str(runs)], cwd=tmp_path, env=env,
                          capture_output=True, text=True, timeout=300)
    assert made.returncode == 0, made.stderr
    (replay,) = runs.glob("*/replay.html")
    page = build_report(RESULTS, tmp_path / "report", runs)
    assert os.path.relpath(replay, page.parent) in page.read_text()

    image, log = render(page.as_uri(), tmp_path / "report.png", (1280, 6000))
    assert not js_errors(log), js_errors(log)
    assert image.std() > 0.05, "the report is blank"
    assert color_pixels(image, "#cfe0f5") > 5000, "no table header is visible"
    assert color_pixels(image, "#1f77b4") > 5000, "no plot is visible"
    assert color_pixels(image, "#ff7f0e") > 2000, "no thesis bars are visible"

    image, log = render(replay.as_uri(), tmp_path / "replay.png")
    assert not js_errors(log), js_errors(log)
    assert image.std() > 0.02, "the replay is a uniform image"
    canvas = image[40:, :]  # below Meshcat's controls bar
    saturation = canvas.max(axis=-1) - canvas.min(axis=-1)
    # Meshcat's background and grid are grey: coloured pixels are the scene's bodies
    assert np.sum(saturation > 0.3) > 2000, "the Meshcat canvas draws no scene"
