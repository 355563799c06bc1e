"""The bed measurements end to end: vibrobed run --json, its one-case archive,
status, the Python reader and the findings script (docs/MEASUREMENTS.md)."""

import json
import math
import subprocess
import sys

import h5py
import numpy as np
import pytest

from vibrobed_app_tests import SCENE, vibrobed
from vibrobed_testlib import SOURCE_DIR

SHORT = ["--set", "run.periods=4", "--set", "run.transient_periods=1", "--set", "init.drag_time=5",
         "--set", "init.preshake_periods=0", "--set", "init.free_settle_time=2", "--set", "measure.phases=2",
         "--set", 'scene.measurements=["delta_z","fields","tube_force","mouth_flux"]']


@pytest.fixture(scope="module")
def bed_case(tmp_path_factory):
    directory = tmp_path_factory.mktemp("bed")
    out = directory / "case.h5"
    r = vibrobed("run", SCENE, *SHORT, "--seed", 3, "--json", "--out", out, cwd=directory)
    assert r.code == 0, r
    return json.loads(r.out.splitlines()[-1]), out, directory


def test_run_json_carries_the_region_means(bed_case):
    summary, _, _ = bed_case
    assert summary["bed_phases"] == 2
    for name in ("packing_fraction_inside", "packing_fraction_outside", "packing_fraction_bulk",
                 "granular_temperature_outside", "pressure_inside", "tube_force_z_inner", "tube_force_n_outer",
                 "mouth_flux_up"):
        assert name in summary and name + "_sem" in summary, name
    # Ring discs sit in the gaps between centre discs: the settled bed covers more than 0.9 of the area.
    assert 0.5 < summary["packing_fraction_bulk"] < 1.0
    assert summary["tube_force_n_outer"] > 0  # the bed presses on the tube's outer faces


def test_archive_holds_the_json_values_bit_for_bit(bed_case):
    summary, out, _ = bed_case
    with h5py.File(out, "r") as f:
        assert int(f.attrs["schema_version"]) >= 3
        assert f["cases/bed_phases"][0] == 2
        for name in ("packing_fraction_inside", "pressure_outside", "tube_force_z_inner", "mouth_flux_up"):
            stored = f[f"cases/{name}"][0]
            want = summary[name]
            assert (math.isnan(stored) and want is None) or np.float64(stored).tobytes() == np.float64(want).tobytes()
        phases = f["cases/tube_force_z_inner_phase"][0]
        assert phases.shape == (16,) and np.isfinite(phases[:2]).all() and np.isnan(phases[2:]).all()


def test_python_reader_and_status_show_them(bed_case):
    summary, out, directory = bed_case
    # The reader in its own interpreter (tools/ on PYTHONPATH): every dataset it documents is in a fresh archive.
    check = ("import sys, vibrobed.archive as va\n"
             "with va.open_archive(sys.argv[1]) as a:\n"
             "    [a.read(n) for n in va.BED_SCHEMA]\n"
             "    print(repr(float(a.case('packing_fraction_bulk')[0])))\n")
    r = subprocess.run([sys.executable, "-c", check, str(out)], capture_output=True, text=True,
                       env={"PYTHONPATH": str(SOURCE_DIR / "tools")})
    assert r.returncode == 0, r.stderr
    assert float(r.stdout) == summary["packing_fraction_bulk"]
    r = vibrobed("status", "--json", out, cwd=directory)
    assert r.code == 0, r
    bed = json.loads(r.out)["aggregates"][0]["bed"]
    assert bed["packing_fraction_bulk"]["mean"] == summary["packing_fraction_bulk"]
    text = vibrobed("status", out, cwd=directory)
    assert "bed measurements" in text.out and "phi in" in text.out


def test_findings_script_on_a_tiny_archive(bed_case):
    _, out, directory = bed_case
    md = directory / "FINDINGS.md"
    r = subprocess.run([sys.executable, "-m", "vibrobed.studies.findings", str(out), "--out", str(md)],
                       cwd=directory, capture_output=True, text=True, env={"PYTHONPATH": str(SOURCE_DIR / "tools")})
    assert r.returncode == 0, r.stderr
    text = md.read_text()
    # One point, no smooth tube: every link that needs a comparison has nothing to compare.
    assert "The conjecture, link by link" in text and "**inconclusive**" in text
    for name in ("findings_inside_outside.png", "findings_level.png", "findings_phases.png"):
        assert (directory / "figures" / name).stat().st_size > 1000
    assert (directory / "figures" / "findings.json").exists()
