"""examples/python/colorize_demo.py runs (on the session's corridor, every 4th point) and writes
its picture, with its results on their truth (it exits 1 otherwise)."""

import json
import subprocess
import sys

import numpy as np

from conftest import REPO


def test_colorize_demo_example_runs(corridor, tmp_path):
    folder, _ = corridor
    script = REPO / "examples" / "python" / "colorize_demo.py"
    run = subprocess.run([sys.executable, str(script), "--dataset", str(folder), "--stride", "4", "--out",
                          str(tmp_path)], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stdout + run.stderr
    png = tmp_path / "colorize_demo.png"
    assert png.stat().st_size > 10_000
    import matplotlib.image

    picture = matplotlib.image.imread(png)
    assert picture.shape[0] > 300 and picture.shape[1] > 1000
    assert np.std(picture[..., :3]) > 0.05, "the picture is not blank"
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["registration_error_m"] < 0.10
