"""Fixtures for the tests of the Python package (tools/vibrobed: reader,
figures, report), run from the source tree: pytest.ini puts tools/ on the
path of this process, and the commands run as `python3 -m vibrobed ...` with
PYTHONPATH=tools (test_python_package.py tests the installed console scripts).

A session makes two REAL archives with the vibrobed binary (env VIBROBED,
default build/src/app/vibrobed): a small campaign swept under mpirun and a
one-case archive with snapshots from `vibrobed run --out`. Other archives
(partial, foreign, newer schema) are derived from them with h5py.
A missing binary or mpirun is a test failure, never a skip.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest
from vibrobed.archive import SCHEMA_VERSION

ROOT = Path(__file__).resolve().parents[2]
TOOLS = ROOT / "tools"
# The interpreter CMake found (VIBROBED_PYTHON from ctest), else the one running pytest.
PYTHON = os.environ.get("VIBROBED_PYTHON") or sys.executable

# tools/env.sh: Open MPI as root, oversubscription on 2 cores, loopback only.
MPI_ENV = {
    "OMPI_ALLOW_RUN_AS_ROOT": "1",
    "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1",
    "OMPI_MCA_rmaps_base_oversubscribe": "1",
    "OMPI_MCA_btl": "self,vader,tcp",
    "OMPI_MCA_btl_tcp_if_include": "lo",
    "OMPI_MCA_oob_tcp_if_include": "lo",
    "OMPI_MCA_pml": "ob1",
}

SCENE = ROOT / "campaigns" / "scenes" / "maeno1995.toml"
SHORT = {"run.periods": 4.0, "run.transient_periods": 1, "init.drag_time": 10.0, "init.free_settle_time": 5.0,
         "init.preshake_periods": 0}

# 2 x 2 grid (Γ x Dc; ω is not an axis: every case has the scene's ω = 3), 2 replicas: 8 cases.
def campaign_text(name: str, replicas: int, seed: int, axes: str, sets: dict | None = None) -> str:
    """A campaign on the paper scene with the short runs of SHORT (or `sets`) and the given [axes] lines."""
    lines = "\n".join(f'"{k}" = {v}' for k, v in (SHORT if sets is None else sets).items())
    return (f'[campaign]\nname = "{name}"\nscene = "{SCENE}"\nreplicas = {replicas}\nseed = {seed}\n\n'
            f"[set]\n{lines}\n\n[axes]\n{axes}")


CAMPAIGN = campaign_text("toolstest", 2, 424242, '"drive.gamma" = [5.0, 7.0]\n"tube.dc" = [30.0, 18.0]\n')
CAMPAIGN_CASES = 8
CAMPAIGN_GRID = 4


def _env() -> dict:
    env = dict(os.environ)
    for k, v in MPI_ENV.items():
        env.setdefault(k, v)
    env["MPLBACKEND"] = "Agg"
    env["PYTHONPATH"] = str(TOOLS)
    return env


@pytest.fixture(scope="session")
def vibrobed() -> str:
    path = os.environ.get("VIBROBED") or str(ROOT / "build" / "src" / "app" / "vibrobed")
    if not (os.path.isfile(path) and os.access(path, os.X_OK)):
        pytest.fail(f"vibrobed binary not found at '{path}': build it (tools/build.sh, or cmake --build BUILD "
                    f"--target vibrobed) or set VIBROBED=/path/to/vibrobed", pytrace=False)
    return path


@pytest.fixture(scope="session")
def work(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("tools")


def _run(cmd, cwd, timeout=600) -> subprocess.CompletedProcess:
    p = subprocess.run(cmd, cwd=cwd, env=_env(), capture_output=True, text=True, timeout=timeout)
    if p.returncode != 0:
        pytest.fail(f"command failed ({p.returncode}): {' '.join(map(str, cmd))}\n"
                    f"stdout:\n{p.stdout[-3000:]}\nstderr:\n{p.stderr[-3000:]}", pytrace=False)
    return p


def sweep(vibrobed: str, directory: Path, name: str, campaign_text: str) -> Path:
    """A real archive of `campaign_text`, swept with mpirun -n 3 (rank 0 schedules, 2 workers) in `directory`."""
    mpirun = shutil.which("mpirun")
    if not mpirun:
        pytest.fail("mpirun not found on PATH (Debian: openmpi-bin)", pytrace=False)
    directory.mkdir()
    (directory / f"{name}.toml").write_text(campaign_text)
    out = directory / f"{name}.h5"
    _run([mpirun, "-n", "3", vibrobed, "sweep", f"{name}.toml", "--out", str(out)], cwd=directory)
    assert out.is_file()
    return out


@pytest.fixture(scope="session")
def campaign_archive(vibrobed, work) -> Path:
    """A real 8-case campaign archive."""
    return sweep(vibrobed, work / "campaign", "toolstest", CAMPAIGN)


@pytest.fixture(scope="session")
def snapshot_archive(vibrobed, work) -> Path:
    """A real one-case archive with snapshots (vibrobed run --out)."""
    d = work / "snapshot"
    d.mkdir()
    out = d / "snap.h5"
    cmd = [vibrobed, "run", str(SCENE)]
    for k, v in SHORT.items():
        cmd += ["--set", f"{k}={v}"]
    cmd += ["--set", "measure.snapshot_every=2",
            "--set", 'scene.measurements=["delta_z","flow","monitors","snapshots"]', "--out", str(out)]
    _run(cmd, cwd=d)
    assert out.is_file()
    return out


# A campaign over two keys that are not the paper's (Γ, ω, Dc stay the scene's 5, 3, 30);
# contact.gamma is the dashpot, not the drive's Γ. 1 replica: 4 cases.
GENERIC_CAMPAIGN = campaign_text("generic", 1, 515151, '"grains.count" = [150, 200]\n"contact.gamma" = [1.0, 2.0]\n')


@pytest.fixture(scope="session")
def generic_archive(vibrobed, work) -> Path:
    """A real 4-case archive of a grains.count × contact.gamma campaign (mpirun -n 3)."""
    return sweep(vibrobed, work / "generic", "generic", GENERIC_CAMPAIGN)


# Statuses of the partial copy: 5 done, 1 failed, 1 running (interrupted), 1 pending.
PARTIAL_STATUS = [2, 2, 1, 2, 3, 0, 2, 2]
PARTIAL_REASON = "torn grain: spring strain 0.95 > 0.9 (test)"


@pytest.fixture(scope="session")
def partial_archive(campaign_archive, work) -> Path:
    """A copy of the campaign archive made partial by editing cases/status (the
    commit mark of each case); its /aggregates are now stale."""
    out = work / "partial.h5"
    shutil.copy(campaign_archive, out)
    with h5py.File(out, "r+") as f:
        f["cases/status"][:] = np.array(PARTIAL_STATUS, dtype=np.int32)
        f["cases/reason"][4] = PARTIAL_REASON.encode()
        f["cases/reason"][2] = b"interrupted (test)"
    return out


@pytest.fixture(scope="session")
def bad_files(work, campaign_archive) -> dict[str, tuple[Path, str]]:
    """{kind: (path, expected message fragment)} of inputs every tool must refuse with exit 2."""
    d = work / "bad"
    d.mkdir()
    text = d / "notes.h5"
    text.write_text("this is not an archive\n")
    foreign = d / "foreign.h5"
    with h5py.File(foreign, "w") as f:
        f["data"] = np.arange(3)
    wrong = d / "wrong_format.h5"
    with h5py.File(wrong, "w") as f:
        f.attrs["format"] = np.bytes_("something-else")
    newer = d / "newer.h5"
    shutil.copy(campaign_archive, newer)
    with h5py.File(newer, "r+") as f:
        f.attrs.modify("schema_version", np.int64(SCHEMA_VERSION + 1))
    return {
        "missing": (d / "does_not_exist.h5", "no such file"),
        "text": (text, "not an HDF5 file"),
        "foreign": (foreign, "not a vibrobed archive"),
        "wrong_format": (wrong, "not a vibrobed archive"),
        "newer": (newer, "newer than this reader"),
    }


def run_tool(tool: str, *args, check: bool = True, cwd=None) -> subprocess.CompletedProcess:
    """`python3 -m vibrobed TOOL ARGS`, TOOL e.g. "report" or "plot delta-z"."""
    cmd = [PYTHON, "-m", "vibrobed", *tool.split(), *map(str, args)]
    p = subprocess.run(cmd, env=_env(), capture_output=True, text=True, timeout=300, cwd=cwd)
    if check and p.returncode != 0:
        pytest.fail(f"{tool} exited {p.returncode}\nstdout:\n{p.stdout[-3000:]}\nstderr:\n{p.stderr[-3000:]}",
                    pytrace=False)
    return p


def describe(tool: str, *args) -> dict:
    p = run_tool(tool, *args, "--describe")
    return json.loads(p.stdout)


@pytest.fixture(scope="session")
def described(campaign_archive, partial_archive, snapshot_archive, work, request):
    """Cache: described(tool, which) runs the tool once with --describe on the
    'campaign', 'partial', 'snapshot' or 'generic' archive and returns its JSON."""
    archives = {"campaign": campaign_archive, "partial": partial_archive, "snapshot": snapshot_archive}
    lazy = {"generic": "generic_archive"}
    out_of = {"plot delta-z": "dz.png", "plot flow": "flow", "plot series": "series",
              "plot snapshot": "snap.png", "report": "report"}
    cache: dict = {}

    def get(tool: str, which: str) -> dict:
        key = (tool, which)
        if which not in archives:
            archives[which] = request.getfixturevalue(lazy[which])
        if key not in cache:
            d = work / "out" / which / tool.replace(" ", "_")
            d.mkdir(parents=True, exist_ok=True)
            cache[key] = describe(tool, archives[which], "--out", d / out_of[tool])
        return cache[key]
    return get
