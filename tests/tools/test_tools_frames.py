"""vibrobed.open(path): the cases as a pandas DataFrame and an xarray Dataset
with the campaign's axis keys as dimensions, on real archives; columns found
generically; figures and report laid out by any campaign's axes."""

from __future__ import annotations

import re
import shutil
import warnings
from pathlib import Path

import h5py
import numpy as np
import pytest

import vibrobed
from vibrobed.frames import MissingColumnsWarning
from conftest import CAMPAIGN_CASES, PARTIAL_STATUS, run_tool


def test_cases_frame(campaign_archive):
    with vibrobed.open(str(campaign_archive)) as a:
        df = a.to_pandas()
        assert list(df.index) == list(range(CAMPAIGN_CASES)) and df.index.name == "case"
        # The axes under their full keys, first; equal to the cases' own Γ and Dc.
        assert list(df.columns[:2]) == ["drive.gamma", "tube.dc"]
        np.testing.assert_array_equal(df["drive.gamma"], a.case("gamma"))
        np.testing.assert_array_equal(df["tube.dc"], a.case("dc"))
        # Every 1-D /cases dataset is a column, with its values.
        one_d = [n for n, d in a.h5["cases"].items() if d.ndim == 1]
        assert set(one_d) <= set(df.columns)
        for name in ("delta_z_mean", "I", "seed", "max_spring_strain"):
            np.testing.assert_array_equal(df[name].to_numpy(), a.case(name), err_msg=name)
        assert "flow_jx" not in df.columns and "params" not in df.columns  # not 1-D
        assert (df["status_name"] == "done").all()
        assert df["host"].map(type).eq(str).all() and df["reason"].eq("").all()
        assert df.attrs["axes"] == ["drive.gamma", "tube.dc"] and df.attrs["units"]["I"] == "grains"


def test_cases_dataset_has_named_axes(campaign_archive):
    with vibrobed.open(str(campaign_archive)) as a:
        ds = a.to_xarray()
        df = a.to_pandas()
    assert dict(ds.sizes) == {"drive.gamma": 2, "tube.dc": 2, "replica": 2}
    np.testing.assert_array_equal(ds["drive.gamma"], [5.0, 7.0])
    np.testing.assert_array_equal(ds["tube.dc"], [18.0, 30.0])
    assert ds["I"].attrs["units"] == "grains" and ds["delta_z_mean"].attrs["description"]
    for c, row in df.iterrows():
        sel = {"drive.gamma": row["drive.gamma"], "tube.dc": row["tube.dc"], "replica": row["replica"]}
        assert float(ds["delta_z_mean"].sel(sel)) == row["delta_z_mean"]
        assert int(ds["case_id"].sel(sel)) == c
    # A mean over the replicas is the stored aggregate.
    with vibrobed.open(str(campaign_archive)) as a:
        grid = a.grid_frame()
    mean = ds["delta_z_mean"].mean("replica")
    for _, g in grid.iterrows():
        assert float(mean.sel({"drive.gamma": g["drive.gamma"], "tube.dc": g["tube.dc"]})) == \
            pytest.approx(g["delta_z_mean"], rel=1e-12)
    assert (grid["drive.omega"] == 3.0).all() and grid.attrs["source"] == "archive"


def test_dataset_of_partial_archive_masks_unfinished_cases(partial_archive):
    with vibrobed.open(str(partial_archive)) as a:
        ds = a.to_xarray()
        everything = a.to_xarray(done_only=False)
        df = a.to_pandas()
        done = a.to_pandas(done_only=True)
    assert list(done.index) == [c for c, s in enumerate(PARTIAL_STATUS) if s == 2]
    for c, row in df.iterrows():
        sel = {"drive.gamma": row["drive.gamma"], "tube.dc": row["tube.dc"], "replica": row["replica"]}
        value = float(ds["I"].sel(sel))
        assert np.isnan(value) == (PARTIAL_STATUS[c] != 2), c
        assert float(everything["I"].sel(sel)) == row["I"]
        assert int(ds["status"].sel(sel)) == PARTIAL_STATUS[c]  # status itself is never masked


def test_new_column_appears_and_missing_one_warns(campaign_archive, tmp_path):
    copy = tmp_path / "changed.h5"
    shutil.copy(campaign_archive, copy)
    with h5py.File(copy, "r+") as f:
        ds = f.create_dataset("cases/new_metric", data=np.arange(CAMPAIGN_CASES, dtype=float) * 0.5)
        ds.attrs["units"] = np.bytes_("widgets")
        del f["cases/max_folded_grains"]
    with vibrobed.open(str(copy)) as a:
        with pytest.warns(MissingColumnsWarning, match="max_folded_grains"):
            df = a.to_pandas()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", MissingColumnsWarning)
            ds = a.to_xarray(done_only=False)
        assert "max_folded_grains" not in df.columns
        np.testing.assert_array_equal(df["new_metric"], np.arange(CAMPAIGN_CASES) * 0.5)
        assert ds["new_metric"].attrs["units"] == "widgets"
        assert float(ds["new_metric"].sel({"drive.gamma": 7.0, "tube.dc": 18.0, "replica": 1})) == \
            0.5 * int(df[(df["drive.gamma"] == 7) & (df["tube.dc"] == 18) & (df["replica"] == 1)].index[0])
    # The report still works without the optional column (its quality note is left out).
    rep = run_tool("report", copy, "--out", tmp_path / "report")
    html = (tmp_path / "report" / "index.html").read_text()
    assert rep.returncode == 0 and "folded grains" not in html and "No case failed." in html


# -- a campaign over other keys: grains.count × contact.gamma ---------------------

def test_generic_axes_tables(generic_archive):
    with vibrobed.open(str(generic_archive)) as a:
        assert a.axes == ["grains.count", "contact.gamma"]
        ds = a.to_xarray()
        grid = a.grid_frame()
    assert dict(ds.sizes) == {"grains.count": 2, "contact.gamma": 2, "replica": 1}
    np.testing.assert_array_equal(ds["grains.count"], [150, 200])
    # The drive's Γ is not an axis here: every case has the scene's 5, whatever contact.gamma is.
    np.testing.assert_array_equal(ds["gamma"], 5.0)
    assert sorted(zip(grid["grains.count"], grid["contact.gamma"])) == [(150, 1), (150, 2), (200, 1), (200, 2)]
    assert (grid["tube.dc"] == 30).all() and (grid["drive.gamma"] == 5).all()


def test_generic_axes_delta_z_figure(described):
    d = described("plot delta-z", "generic")
    (fig,) = d["figures"]
    assert d["layout"] == {"x": "grains.count", "panels": "contact.gamma", "series": ["drive.omega"]}
    assert [p["title"] for p in fig["panels"]] == ["(a) contact.gamma = 1", "(b) contact.gamma = 2"]
    assert all(p["xlabel"] == "grains.count" for p in fig["panels"])
    assert "Δz against grains.count" in fig["suptitle"]
    # Each point sits at its own grains.count, not at the (constant) Dc.
    assert sorted((p["x"], p["panel"]) for p in d["points"]) == [(150, 1), (150, 2), (200, 1), (200, 2)]
    assert all(p["dc"] == 30 for p in d["points"])


def test_generic_axes_choice_and_bad_key(generic_archive, tmp_path):
    p = run_tool("plot delta-z", generic_archive, "--x", "contact.gamma", "--out", tmp_path / "g.png", "--describe")
    assert '"panels": "grains.count"' in p.stdout and "(a) grains.count = 150" in p.stdout
    bad = run_tool("plot delta-z", generic_archive, "--x", "gamma", "--out", tmp_path / "x.png", check=False)
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1
    assert "'gamma' is not an axis" in bad.stderr and "contact.gamma" in bad.stderr
    assert not (tmp_path / "x.png").exists()


def test_generic_axes_flow_figure(described):
    d = described("plot flow", "generic")
    (fig,) = d["figures"]
    assert (d["columns"], d["rows"]) == ("grains.count", "contact.gamma")
    assert Path(fig["file"]).name == "flow_dc30.png" and "columns grains.count, rows contact.gamma" in fig["suptitle"]
    heads = sorted(p["title"].split("\n")[0] for p in fig["panels"])
    assert heads == ["grains.count=150, contact.gamma=1", "grains.count=150, contact.gamma=2",
                     "grains.count=200, contact.gamma=1", "grains.count=200, contact.gamma=2"]
    assert all(p["quivers"] == 1 for p in fig["panels"])


def test_generic_axes_report(described):
    d = described("report", "generic")
    html = Path(d["html"]).read_text()
    assert d["errors"] == []
    assert "<th class=\"\">grains.count</th><th class=\"\">contact.gamma</th>" in html
    (dz,) = [f for f in d["figures"] if f["name"] == "delta_z.png"]
    assert dz["caption"].startswith("Δz = z_i − z_o against grains.count, one panel per contact.gamma")
    assert len(re.findall(r"<td[^>]*>-?[\d.]+ \(n=1\)</td>", html)) >= 4  # Δz and I per point, one replica
