"""The package as a user installs it: tools/install_python.sh (pip install
--no-build-isolation --no-deps, no network) into a fresh venv that sees
Debian's h5py, numpy, matplotlib, pandas and xarray; then `import vibrobed`
and the console scripts from a directory outside the source tree, on a real
archive. Also: no sys.path edits anywhere in tools/ and tests/."""

from __future__ import annotations

import json
import os
import re
import subprocess
from pathlib import Path

import pytest

from conftest import MPI_ENV, PYTHON, ROOT, TOOLS


def clean_env() -> dict:
    """The environment without PYTHONPATH: only what the venv installed is importable."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env.update(MPI_ENV)
    env["MPLBACKEND"] = "Agg"
    return env


def sh(cmd, cwd, timeout=300) -> subprocess.CompletedProcess:
    return subprocess.run([str(c) for c in cmd], cwd=cwd, env=clean_env(), capture_output=True, text=True,
                          timeout=timeout)


@pytest.fixture(scope="module")
def venv(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("venv")
    env = root / "env"
    p = sh([PYTHON, "-m", "venv", "--system-site-packages", env], cwd=root)
    assert p.returncode == 0, p.stderr
    before = sorted(TOOLS.iterdir())
    p = sh([TOOLS / "install_python.sh", env / "bin" / "python"], cwd=root, timeout=600)
    assert p.returncode == 0, f"install_python.sh failed:\n{p.stdout}\n{p.stderr}"
    assert "installing vibrobed" in p.stderr
    # It builds from a copy: nothing (build/, *.egg-info) is left in the source tree.
    assert sorted(TOOLS.iterdir()) == before
    return env


def test_installed_package_imports_outside_the_tree(venv, tmp_path):
    p = sh([venv / "bin" / "python", "-c",
            "import json, vibrobed, vibrobed.figures.flow, vibrobed.studies.sched_sim; "
            "print(json.dumps([vibrobed.__file__, vibrobed.__version__]))"], cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    path, version = json.loads(p.stdout)
    assert Path(path).is_relative_to(venv), path  # the installed copy, not tools/vibrobed
    assert not Path(path).is_relative_to(ROOT)
    cmake = (ROOT / "CMakeLists.txt").read_text()
    assert re.search(rf"project\(vibrobed VERSION {re.escape(version)}\b", cmake), version


def test_install_is_idempotent(venv, tmp_path):
    p = sh([TOOLS / "install_python.sh", venv / "bin" / "python"], cwd=tmp_path)
    assert p.returncode == 0 and p.stderr == "" and p.stdout == "", (p.stdout, p.stderr)


def test_console_scripts_on_a_real_archive(venv, campaign_archive, tmp_path):
    report = venv / "bin" / "vibrobed-report"
    plot = venv / "bin" / "vibrobed-plot"
    assert report.is_file() and plot.is_file()
    p = sh([report, campaign_archive, "--out", tmp_path / "rep", "--describe"], cwd=tmp_path)
    assert p.returncode == 0, p.stderr[-3000:]
    d = json.loads(p.stdout)
    assert d["errors"] == [] and Path(d["html"]) == tmp_path / "rep" / "index.html"
    assert [f["name"] for f in d["figures"]] == ["delta_z.png", "flow_dc30.png", "flow_dc18.png", "series_p1.png"]
    html = (tmp_path / "rep" / "index.html").read_text()
    assert "8 of 8 cases done (complete)" in html and "by vibrobed-report 0.1.0" in html
    p = sh([plot, "delta-z", campaign_archive, "--out", tmp_path / "dz.png"], cwd=tmp_path)
    assert p.returncode == 0 and p.stdout.strip() == str(tmp_path / "dz.png"), p.stderr
    assert (tmp_path / "dz.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_console_script_errors(venv, tmp_path):
    plot = venv / "bin" / "vibrobed-plot"
    p = sh([plot, "histogram", "x.h5"], cwd=tmp_path)
    assert p.returncode == 2 and "vibrobed-plot: error: unknown plot kind 'histogram'" in p.stderr
    p = sh([plot], cwd=tmp_path)
    assert p.returncode == 2 and p.stderr.startswith("usage: vibrobed-plot {delta-z,flow,series,snapshot}")
    for script in ("vibrobed-report", "vibrobed-plot"):
        p = sh([venv / "bin" / script, "--version"], cwd=tmp_path)
        assert p.returncode == 0 and p.stdout == f"{script} 0.1.0\n", (p.stdout, p.stderr)
    p = sh([venv / "bin" / "vibrobed-report", tmp_path / "missing.h5"], cwd=tmp_path)
    lines = p.stderr.strip().splitlines()
    assert p.returncode == 2 and len(lines) == 1 and lines[0].startswith("vibrobed-report: error: ")
    assert "no such file" in lines[0]


def test_no_sys_path_edits():
    offenders = []
    for base in (ROOT / "tools", ROOT / "tests"):
        for path in base.rglob("*.py"):
            text = path.read_text(encoding="utf-8", errors="replace")
            if re.search(r"sys\.path\.(insert|append|extend)|sys\.path\s*\+?=", text):
                offenders.append(str(path.relative_to(ROOT)))
    assert offenders == [], f"sys.path edits in {offenders}: use the package (tools/install_python.sh) or pytest.ini"
