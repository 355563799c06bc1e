"""The figures (vibrobed-plot) and the report (vibrobed-report), run as subprocesses on real archives."""

from __future__ import annotations

import json
import re
import shutil
import signal
import subprocess
import time
from html import escape as html_escape
from pathlib import Path

import h5py
import numpy as np
import pytest

import vibrobed.archive as va
from vibrobed_testlib import signal_job, wait_session_gone  # jobs killed as a whole (tests/common, pytest.ini)
from conftest import CAMPAIGN, CAMPAIGN_CASES, PARTIAL_REASON, run_tool
from conftest import _env as conftest_env

TOOLS = ["plot delta-z", "plot flow", "plot series", "plot snapshot", "report"]
PNG = b"\x89PNG\r\n\x1a\n"



def kill_session(proc, timeout=30):
    """kill -9 of the whole job started in its own session, then wait until every rank is gone,
    so that no rank commits another case after the kill."""
    signal_job(proc, signal.SIGKILL)
    proc.wait(timeout=timeout)
    wait_session_gone(proc.pid, timeout)

def assert_png(path, min_bytes=15_000):
    p = Path(path)
    assert p.is_file(), p
    data = p.read_bytes()
    assert data[:8] == PNG, f"{p} is not a PNG"
    assert len(data) > min_bytes, f"{p} is only {len(data)} bytes"


def titles(desc: dict) -> list[str]:
    return [p["title"] for f in desc["figures"] for p in f["panels"]]


# -- Δz figure --------------------------------------------------------------

def test_delta_z_figure(described):
    d = described("plot delta-z", "campaign")
    (fig,) = d["figures"]
    assert_png(fig["file"])
    assert [p["title"] for p in fig["panels"]] == ["(a) Γ = 5", "(b) Γ = 7"]
    for p in fig["panels"]:
        assert "Dc" in p["xlabel"]
        assert p["legend"] == ["◇ ω = 3"]  # ω is not an axis: one marker only
        assert p["containers"] == 1  # one errorbar series
    assert "Δz" in fig["panels"][0]["ylabel"]
    assert "toolstest" in fig["suptitle"] and "PARTIAL" not in fig["suptitle"]
    assert not d["partial"]
    pts = d["points"]
    assert sorted((p["gamma"], p["dc"]) for p in pts) == [(5, 18), (5, 30), (7, 18), (7, 30)]
    assert all(p["n"] == 2 and len(p["replicas"]) == 2 for p in pts)


def test_delta_z_figure_partial(described):
    d = described("plot delta-z", "partial")
    (fig,) = d["figures"]
    assert_png(fig["file"])
    assert d["partial"] and "PARTIAL: 5 of 8 cases done" in fig["suptitle"]
    assert all("partial" in t for t in titles(d))
    # Only done cases: grid point 1 (cases 2 running, 3 done) has n = 1, grid point 2 (4 failed, 5 pending) none.
    n = {(p["gamma"], p["dc"]): p["n"] for p in d["points"]}
    assert n == {(5, 30): 2, (5, 18): 1, (7, 18): 2}


# -- flow figure --------------------------------------------------------------

def test_flow_figures(described):
    d = described("plot flow", "campaign")
    files = [Path(f["file"]).name for f in d["figures"]]
    assert files == ["flow_dc30.png", "flow_dc18.png"]
    for f, dc in zip(d["figures"], ("30", "18")):
        assert_png(f["file"])
        assert f"Dc = {dc}" in f["suptitle"]
        ts = [p["title"] for p in f["panels"]]
        assert [t.split("\n")[0] for t in ts] == ["Γ=5, ω=3", "Γ=7, ω=3"]
        for p in f["panels"]:
            assert re.search(r"I = [\d.]+ ± [\d.]+ \(n=2\)", p["title"]), p["title"]
            assert p["quivers"] == 1
            assert p["xlabel"] == "x (vessel frame)"
            assert p["lines"] >= 3  # vessel outline + 2 tube columns
        assert f["panels"][0]["ylabel"] == "z (vessel frame)"


def test_flow_figures_partial(described):
    d = described("plot flow", "partial")
    assert all("PARTIAL: 5 of 8 cases done" in f["suptitle"] for f in d["figures"])
    ts = titles(d)
    assert all("partial" in t for t in ts)
    # Γ=7, Dc=30 has no done case: an empty panel saying so, no arrows.
    (f30,) = [f for f in d["figures"] if f["file"].endswith("dc30.png")]
    empty = [p for p in f30["panels"] if p["title"].startswith("Γ=7")]
    assert empty and empty[0]["quivers"] == 0 and "no case done yet" in empty[0]["texts"]


# -- time series ---------------------------------------------------------------

def test_series_figure(described):
    d = described("plot series", "campaign")
    (fig,) = d["figures"]
    assert_png(fig["file"])
    panels = fig["panels"]
    assert len(panels) == 2 * CAMPAIGN_CASES  # z panel + Δz panel per case
    z_titles = [p["title"] for p in panels if p["title"]]
    assert len(z_titles) == CAMPAIGN_CASES
    assert z_titles[0] == "Γ=5, Dc=30\ncase 0, replica 0"
    assert sum(p["lines"] >= 2 for p in panels[0::2]) == CAMPAIGN_CASES  # z_i and z_o in every case
    assert any(p["ylabel"] == "Δz" for p in panels)


def test_series_figure_partial(described):
    d = described("plot series", "partial")
    (fig,) = d["figures"]
    assert "PARTIAL" in fig["suptitle"]
    zp = fig["panels"][0::2]
    assert all("partial" in p["title"] for p in zp)
    assert zp[2]["lines"] == 0 and zp[2]["texts"] == ["running: interrupted (test)"]
    assert zp[4]["texts"][0].startswith("failed: torn grain")
    assert zp[5]["texts"] == ["pending"]


def test_series_pages(campaign_archive, tmp_path):
    p = run_tool("plot series", campaign_archive, "--out", tmp_path / "s", "--rows", "1", "--describe")
    d = json.loads(p.stdout)
    assert [Path(f["file"]).name for f in d["figures"]] == [f"s_p{k}.png" for k in range(1, 5)]
    assert "page 4 of 4" in d["figures"][-1]["suptitle"]


# -- snapshot ----------------------------------------------------------------

def test_snapshot_figure(described):
    d = described("plot snapshot", "snapshot")
    (fig,) = d["figures"]
    assert_png(fig["file"], 30_000)
    (panel,) = fig["panels"]
    assert panel["title"].startswith("case 0: Γ=5, ω=3, Dc=30, replica 0\nframe ")
    assert "200 grains" in panel["title"]
    # vessel discs, tube discs, centre discs, ring discs, velocity segments
    assert panel["collections"] == 5
    assert panel["xlabel"].startswith("x (lab frame") and panel["ylabel"].startswith("z (lab frame")
    assert any(t.startswith("velocity ×") for t in panel["legend"])
    assert "ring disc (R=0.5)" in panel["legend"] and "centre disc (R=3)" in panel["legend"]


def test_snapshot_frame_selection(snapshot_archive, tmp_path):
    p = run_tool("plot snapshot", snapshot_archive, "--frame", "0", "--out", tmp_path / "f0.png", "--describe")
    d = json.loads(p.stdout)
    assert d["frame"] == 0 and "frame 0: t = 0.000" in d["figures"][0]["panels"][0]["title"]
    assert_png(tmp_path / "f0.png")
    bad = run_tool("plot snapshot", snapshot_archive, "--frame", "99", "--out", tmp_path / "x.png", check=False)
    assert bad.returncode == 2 and "frame 99" in bad.stderr and not (tmp_path / "x.png").exists()
    bad = run_tool("plot snapshot", snapshot_archive, "--case", "3", "--out", tmp_path / "x.png", check=False)
    assert bad.returncode == 2 and "out of range" in bad.stderr


def test_snapshot_needs_snapshots(campaign_archive, tmp_path):
    p = run_tool("plot snapshot", campaign_archive, "--out", tmp_path / "x.png", check=False)
    assert p.returncode == 2
    assert "has no snapshots" in p.stderr and len(p.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "x.png").exists()


# -- one-case archive without axes through every figure -------------------------

@pytest.mark.parametrize("tool", ["plot delta-z", "plot flow", "plot series"])
def test_single_case_archive(described, tool):
    d = described(tool, "snapshot")
    assert d["figures"] and not d["partial"]
    for f in d["figures"]:
        assert_png(f["file"], 8_000)
    if tool == "plot delta-z":
        assert [p["title"] for p in d["figures"][0]["panels"]] == ["(a) Γ = 5"]
    if tool == "plot flow":
        assert Path(d["figures"][0]["file"]).name == "flow_dc30.png"
        assert "(n=1)" in d["figures"][0]["panels"][0]["title"]


# -- report ----------------------------------------------------------------

def test_report(described):
    d = described("report", "campaign")
    html = Path(d["html"]).read_text()
    assert d["errors"] == [] and not d["partial"] and "PARTIAL" not in html
    names = [f["name"] for f in d["figures"]]
    assert names == ["delta_z.png", "flow_dc30.png", "flow_dc18.png", "series_p1.png"]
    for n in names:
        assert_png(Path(d["html"]).parent / n)
        assert f"src='{n}'" in html
    assert "8 of 8 cases done (complete)" in html
    assert html.count("of 2</td>") == 4  # done/failed column, one row per grid point
    assert len(re.findall(r"<td[^>]*>-?[\d.]+ ± [\d.]+ \(n=2\)</td>", html)) == 8  # Δz and I, 4 points
    assert "I − noise floor ± sem" in html  # docs/STATISTICS.md 6, one cell per grid point
    assert len(re.findall(r"<td[^>]*>-?[\d.]+ ± [\d.]+( \*)?</td>", html)) == 4
    assert "No case failed." in html
    assert 'name = &quot;toolstest&quot;' in html  # campaign text
    assert re.search(r"<td class=\"l\">([0-9a-f]{40}|unknown)</td>", html)  # git commit
    assert "sweep" in html and "toolstest.toml" in html  # the runs table


def test_report_partial(described):
    d = described("report", "partial")
    html = Path(d["html"]).read_text()
    assert d["partial"] and d["banner"] == "PARTIAL: 5 of 8 cases done"
    assert "<div class='banner'>PARTIAL: 5 of 8 cases done" in html
    assert html_escape(PARTIAL_REASON) in html
    assert "Unfinished cases (2)" in html and "interrupted (test)" in html
    assert "computed here from the done cases" in html
    assert all("PARTIAL" in f["suptitle"] for f in d["figures"])


def test_report_with_snapshot(described):
    d = described("report", "snapshot")
    assert "snapshot.png" in [f["name"] for f in d["figures"]]
    assert "written by &#x27;vibrobed run&#x27;" in Path(d["html"]).read_text()  # its campaign text


# -- bad inputs ----------------------------------------------------------------

@pytest.mark.parametrize("tool", TOOLS)
@pytest.mark.parametrize("kind", ["missing", "text", "foreign", "wrong_format", "newer"])
def test_bad_input_exits_2(bad_files, tool, kind, tmp_path):
    path, fragment = bad_files[kind]
    p = run_tool(tool, path, "--out", tmp_path / "out", check=False)
    assert p.returncode == 2, (p.returncode, p.stderr)
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and "error:" in lines[0] and fragment in lines[0], p.stderr
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize("tool", TOOLS)
def test_usage_error_exits_2(tool):
    p = run_tool(tool, check=False)
    assert p.returncode == 2 and "usage:" in p.stderr


# -- a real kill -9 in the middle of a sweep, then resume -------------------------

def test_killed_sweep_then_resume(vibrobed, work):
    mpirun = shutil.which("mpirun")
    assert mpirun, "mpirun not found on PATH"
    d = work / "killed"
    d.mkdir()
    text = CAMPAIGN.replace('"run.periods" = 4.0', '"run.periods" = 8.0').replace('"toolstest"', '"killed"')
    (d / "killed.toml").write_text(text)
    out = d / "killed.h5"
    log = open(d / "sweep.log", "w")
    proc = subprocess.Popen([mpirun, "-n", "3", vibrobed, "sweep", "killed.toml", "--out", str(out)], cwd=d,
                            env=conftest_env(), stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    try:
        deadline = time.time() + 300
        done = 0
        while done < 1:
            assert proc.poll() is None, f"the sweep ended (exit {proc.returncode}) before it could be killed"
            assert time.time() < deadline, "no case done within 300 s"
            time.sleep(0.1)
            if out.exists():
                try:
                    with h5py.File(out, "r") as f:
                        done = int(np.count_nonzero(f["cases/status"][:] == 2))
                except (OSError, KeyError):
                    pass
        kill_session(proc)  # mpirun and every rank (each rank has its own process group)
    finally:
        if proc.poll() is None:
            kill_session(proc)
        log.close()

    with va.open_archive(str(out)) as a:
        assert a.partial, a.counts
        k = a.n_done
        assert 1 <= k < CAMPAIGN_CASES
        assert a.stored_aggregates() is None  # never written: the run was killed
        assert a.aggregates()["source"] == "computed"
        assert np.all(np.isfinite(a.case("delta_z_mean")[a.done])) and np.all(np.isfinite(a.case("I")[a.done]))
        assert [r["exit_code"] for r in a.runs()] == [-1]
    dz = json.loads(run_tool("plot delta-z", out, "--out", d / "dz.png", "--describe").stdout)
    assert f"PARTIAL: {k} of {CAMPAIGN_CASES} cases done" in dz["figures"][0]["suptitle"]
    rep = json.loads(run_tool("report", out, "--out", d / "report", "--describe").stdout)
    assert rep["banner"] == f"PARTIAL: {k} of {CAMPAIGN_CASES} cases done"
    assert f"PARTIAL: {k} of {CAMPAIGN_CASES} cases done" in Path(rep["html"]).read_text()

    p = subprocess.run([mpirun, "-n", "3", vibrobed, "resume", str(out)], cwd=d, env=conftest_env(),
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr[-3000:]
    with va.open_archive(str(out)) as a:
        assert not a.partial and a.n_done == CAMPAIGN_CASES
        assert a.aggregates()["source"] == "archive"
        assert [r["kind"] for r in a.runs()] == ["sweep", "resume"]
        interrupted = [t for t in a.attempts() if t["outcome"] == 0]
        assert interrupted, "the killed sweep's running attempts should be marked interrupted"
    rep = json.loads(run_tool("report", out, "--out", d / "report2", "--describe").stdout)
    html = Path(rep["html"]).read_text()
    assert not rep["partial"] and "PARTIAL" not in html and "interrupted (job ended)" in html


def test_report_explains_every_check_and_flag(campaign_archive, tmp_path):
    """The report shows the grid points' checks and the cases' stationarity, and says what each
    data-quality flag means and whether it matters, where it appears."""
    import h5py

    from vibrobed import report

    copy = tmp_path / "flags.h5"
    shutil.copy(campaign_archive, copy)
    with h5py.File(copy, "r+") as f:
        for name in ("max_grains_outside", "max_below_bottom", "stationarity_flags", "modified"):
            f["cases/" + name][:] = 0
        f["cases/max_grains_outside"][0] = 2
        f["cases/max_below_bottom"][1] = 3
        f["cases/stationarity_flags"][2] = 1 | (4 << 8)  # delta z drift, I few samples
        f["cases/modified"][3] = 1
    with va.open_archive(str(copy)) as a:
        notes = " ".join(text for _, text in report.quality_notes(a))
        assert "grains found outside the vessel: 1 case(s): 0" in notes and "leak" in notes and "plate" in notes
        assert "sub-particles below the bottom line: 1 case(s): 1" in notes and "does not matter" in notes
        assert "modified by a physics override" in notes
        assert a.nonstationary_cases()[0]["flags"] == ["delta z: drift", "I: few_samples"]
        computed = a.compute_aggregates()
        assert computed["flags"][0] & 16 and computed["flags"][1] & 32  # few replicas; case 3 is grid point 1
        html = report.render(a, [], [])
    for _, name, _, meaning in va.AGGREGATE_FLAGS:
        assert f"<b>{name}</b>" in html and report.esc(meaning) in html, name
    for _, name, meaning in va.STATIONARITY_FLAGS:
        assert f"<b>{name}</b>" in html and report.esc(meaning) in html, name
    assert "memory flagged at 0 of 4 grid points (0.04 expected by chance at p &lt; 0.01)" in html
    assert "4 of 4 grid points flagged" in html and "halves p (Δz)" in html and "memory slope ± se (p)" in html
    assert "delta z: drift, I: few_samples" in html
