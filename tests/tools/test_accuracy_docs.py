"""The work-precision figure in the README and docs/ACCURACY.md is drawn from
docs/accuracy/*.csv: the table stage of vibrobed.studies.accuracy rebuilds the
combined table from the measured CSVs exactly, and the plot stage draws every
figure the documents show."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
ACCURACY = ROOT / "docs" / "accuracy"


def test_table_and_figures_are_rebuilt_from_the_measured_csvs(tmp_path):
    out = tmp_path / "accuracy"
    shutil.copytree(ACCURACY, out)
    for png in out.glob("*.png"):
        png.unlink()
    env = dict(os.environ, MPLBACKEND="Agg", PYTHONPATH=str(ROOT / "tools"))
    p = subprocess.run([sys.executable, "-m", "vibrobed.studies.accuracy", "--root", str(ROOT), "--out", str(out),
                        "--stages", "table,plot"], capture_output=True, text=True, env=env, timeout=300)
    assert p.returncode == 0, p.stderr
    assert (out / "work_precision.csv").read_bytes() == (ACCURACY / "work_precision.csv").read_bytes(), \
        "docs/accuracy/work_precision.csv is not what the measured CSVs give: redraw with --stages table,plot"
    shown = set(re.findall(r"docs/accuracy/(\w+\.png)", (ROOT / "README.md").read_text()))
    shown |= set(re.findall(r"\(accuracy/(\w+\.png)\)", (ROOT / "docs" / "ACCURACY.md").read_text()))
    assert "work_precision.png" in shown
    for name in shown:
        assert (out / name).stat().st_size > 10_000, name
        assert (ACCURACY / name).exists(), name
