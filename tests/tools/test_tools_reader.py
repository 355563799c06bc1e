"""The reader (vibrobed.archive) against real archives and src/archive/schema.cpp."""

from __future__ import annotations

import re
import shutil

import h5py
import numpy as np
import pytest

import vibrobed.archive as va
from conftest import CAMPAIGN_CASES, CAMPAIGN_GRID, PARTIAL_REASON, PARTIAL_STATUS, ROOT


def schema_cpp() -> dict[str, str]:
    """{dataset: units} parsed from src/archive/schema.cpp."""
    text = (ROOT / "src" / "archive" / "schema.cpp").read_text()
    rows = re.findall(r'\{"([a-z_]+/[A-Za-z_]+)",\s*T::\w+,\s*S::\w+,\s*"([^"]*)"', text)
    assert len(rows) > 50, "could not parse src/archive/schema.cpp"
    return dict(rows)


def test_reader_schema_matches_schema_cpp():
    cpp = schema_cpp()
    assert set(va.SCHEMA) == set(cpp), (f"only in schema.cpp: {sorted(set(cpp) - set(va.SCHEMA))}; "
                                        f"only in the reader: {sorted(set(va.SCHEMA) - set(cpp))}")
    for name, units in cpp.items():
        assert va.SCHEMA[name][1] == units, name


def test_reader_knows_which_datasets_are_new_in_version_2():
    text = (ROOT / "src" / "archive" / "schema.cpp").read_text()
    since_2 = set(re.findall(r'\{"([a-z_]+/[A-Za-z_]+)",[^{}]*?, 2\}', text, re.S))
    assert since_2 and set(va.SINCE_2) == since_2, sorted(set(va.SINCE_2) ^ since_2)


def test_reader_knows_which_datasets_are_new_in_version_3():
    text = (ROOT / "src" / "archive" / "schema.cpp").read_text()
    since_3 = set(re.findall(r'\{"([a-z_]+/[A-Za-z_]+)",[^{}]*?, 3\}', text, re.S))
    assert since_3 and set(va.SINCE_3) == since_3, sorted(set(va.SINCE_3) ^ since_3)


def test_reader_knows_which_datasets_are_new_in_version_4():
    text = (ROOT / "src" / "archive" / "schema.cpp").read_text()
    since_4 = set(re.findall(r'\{"([a-z_]+/[A-Za-z_]+)",[^{}]*?, 4\}', text, re.S))
    assert since_4 and set(va.SINCE_4) == since_4, sorted(set(va.SINCE_4) ^ since_4)


def test_archive_md_documents_every_dataset():
    doc = (ROOT / "docs" / "ARCHIVE.md").read_text()
    missing = [n for n in schema_cpp() if f"`{n}`" not in doc and f"`{n.split('/')[1]}`" not in doc]
    assert not missing, f"docs/ARCHIVE.md does not mention: {missing}"
    for attr in va.INT_ATTRIBUTES + va.STRING_ATTRIBUTES:
        assert f"`{attr}`" in doc, attr


def test_open_campaign_archive(campaign_archive):
    with va.open_archive(str(campaign_archive)) as a:
        assert a.format == "vibrobed-archive" and a.schema_version == va.SCHEMA_VERSION
        assert a.campaign_name == "toolstest"
        assert a.axes == ["drive.gamma", "tube.dc"]
        assert (a.n_cases, a.grid_points, a.replicas) == (CAMPAIGN_CASES, CAMPAIGN_GRID, 2)
        assert (a.flow_nx, a.flow_nz) == (15, 23)
        assert a.snapshot_frames == 0 and a.sub_particles == 1000
        assert a.counts == {"pending": 0, "running": 0, "done": CAMPAIGN_CASES, "failed": 0, "reserved": 0}
        assert not a.partial
        np.testing.assert_array_equal(a.grid_params, [[5, 30], [5, 18], [7, 30], [7, 18]])
        assert a.grid_label(1) == "Γ=5, Dc=18"
        np.testing.assert_array_equal(a.case("omega"), 3.0)
        assert a.case("flow_jx").shape == (CAMPAIGN_CASES, 23, 15)
        assert a.case_row("flow_jz", 3).shape == (23, 15)
        assert a.units("cases/I") == "grains" and a.units("delta_z_mean") == "length"
        # Done cases carry finite results.
        assert np.all(np.isfinite(a.case("delta_z_mean"))) and np.all(np.isfinite(a.case("I")))
        np.testing.assert_array_equal(a.case("dc"), [30, 30, 18, 18, 30, 30, 18, 18])
        geo = a.geometry(2)
        assert (geo.width, geo.height, geo.hs, geo.hc, geo.dc, geo.tube) == (90, 135, 45, 105, 18, True)
        assert geo.tube_columns() == (36.0, 54.0) and geo.per_grain == 5
        runs = a.runs()
        assert [r["kind"] for r in runs] == ["sweep"] and runs[0]["exit_code"] == 0
        assert len(a.attempts()) == CAMPAIGN_CASES and a.failures() == []
        prov = a.provenance()
        assert re.fullmatch(r"[0-9a-f]{40}|unknown", prov["git_commit"])
        assert 'name = "toolstest"' in prov["campaign_text"] and "[grains]" in prov["scene_text"]
        with pytest.raises(va.ArchiveError, match="no snapshots"):
            a.case("snapshot_x")
        with pytest.raises(va.ArchiveError, match="not a dataset"):
            a.case("not_a_column")


def test_every_dataset_is_documented_and_shaped(campaign_archive, snapshot_archive):
    for path, snapshots in ((campaign_archive, False), (snapshot_archive, True)):
        with va.open_archive(str(path)) as a:
            present = []
            a.h5.visititems(lambda n, o: present.append(n) if isinstance(o, h5py.Dataset) else None)
            undocumented = set(present) - set(va.SCHEMA) - set(va.BED_SCHEMA) - set(va.PROVENANCE_TEXTS)
            assert not undocumented, f"{path.name}: datasets not in the schema: {undocumented}"
            dims = {"cases": a.n_cases, "axes": max(1, len(a.axes)), "max_periods": a.max_periods,
                    "max_window": a.max_window, "flow_nx": a.flow_nx, "flow_nz": a.flow_nz,
                    "snapshot_frames": a.snapshot_frames, "sub_particles": a.sub_particles,
                    "grid_points": a.grid_points, "adaptive_rounds": a.adaptive_rounds}
            # The bed measurements' generated datasets too: names, units and shapes as the C++ writes them.
            for name, (shape, units) in {**va.SCHEMA, **va.BED_SCHEMA}.items():
                if name in va.SNAPSHOT_DATASETS and not snapshots:
                    assert name not in a.h5
                    continue
                if name in va.ADAPTIVE_DATASETS and a.adaptive_rounds == 0:
                    assert name not in a.h5  # only in adaptive campaigns
                    continue
                assert name in a.h5, f"{path.name}: {name} missing"
                ds = a.h5[name]
                assert va._text(ds.attrs["units"]) == units, name
                assert va._text(ds.attrs["description"]), name
                if name.startswith(("attempts/", "runs/")):
                    continue  # extensible
                want = tuple(int(p) if p.isdigit() else dims[p] for p in shape.split(","))
                assert ds.shape == want, f"{name}: {ds.shape} != {want}"


def test_status_names_come_from_the_archive(campaign_archive, tmp_path):
    """cases/status carries its code table (attribute 'enum', from the C++ kCaseStatusNames); an archive
    written before that attribute is read from the codes its description lists."""
    cpp = (ROOT / "include" / "vibrobed" / "core" / "case_result.hpp").read_text()
    names = re.search(r"kCaseStatusNames = \{([^}]*)\}", cpp).group(1)
    expected = dict(enumerate(re.findall(r'"([a-z]+)"', names)))
    assert expected[2] == "done" and len(expected) == 5
    with h5py.File(campaign_archive, "r") as f:
        assert va._text(f["cases/status"].attrs["enum"]).splitlines() == [f"{c} {n}" for c, n in expected.items()]
    old = tmp_path / "before_the_enum_attribute.h5"
    shutil.copy(campaign_archive, old)
    with h5py.File(old, "r+") as f:
        ds = f["cases/status"]
        del ds.attrs["enum"]
        ds.attrs["description"] = np.bytes_(
            "0 pending, 1 running, 2 done, 3 failed, 4 reserved (an adaptive replica not requested)")
    for path in (campaign_archive, old):
        with va.open_archive(str(path)) as a:
            assert a.status_names == expected
            assert a.status_code("done") == 2 and a.status_name(3) == "failed"
            assert a.counts["done"] == CAMPAIGN_CASES and bool(a.done.all())
            with pytest.raises(va.ArchiveError, match="no case status 'finished'"):
                a.status_code("finished")


def test_stored_aggregates_agree_with_case_rows(campaign_archive):
    with va.open_archive(str(campaign_archive)) as a:
        stored, computed = a.stored_aggregates(), a.compute_aggregates()
        assert stored is not None and a.aggregates()["source"] == "archive"
        for k in ("delta_z_mean", "delta_z_sd", "delta_z_sem", "I_mean", "I_sd", "I_sem") + va.LIMIT_AGGREGATES:
            np.testing.assert_allclose(stored[k], computed[k], rtol=1e-12, equal_nan=True, err_msg=k)
        # The noise floor is measured (schema 3): positive, below I's walk bound, and I - floor per grid point.
        floor = a.case("I_noise_floor")
        assert np.all(floor > 0) and np.all(a.case("I_noise_walk") > floor)
        assert np.all(np.isfinite(stored["I_excess_sem"]))
        for k in ("delta_z_n", "I_n", "done", "failed"):
            np.testing.assert_array_equal(stored[k], computed[k], err_msg=k)
        np.testing.assert_array_equal(stored["done"], 2)
        # sem of 2 replicas = |a - b| / 2.
        dz = a.case("delta_z_mean")
        for g in range(a.grid_points):
            c = a.cases_of(g)
            assert stored["delta_z_sem"][g] == pytest.approx(abs(dz[c[0]] - dz[c[1]]) / 2)


def test_unwritten_aggregates_are_computed(campaign_archive, tmp_path):
    copy = tmp_path / "noagg.h5"
    shutil.copy(campaign_archive, copy)
    with h5py.File(copy, "r+") as f:
        for k in ("done", "failed", "delta_z_n", "I_n"):
            f["aggregates/" + k][:] = -1
        for k in ("delta_z_mean", "delta_z_sem", "I_mean", "I_sem"):
            f["aggregates/" + k][:] = np.nan
    with va.open_archive(str(copy)) as a, va.open_archive(str(campaign_archive)) as ref:
        assert a.stored_aggregates() is None
        agg = a.aggregates()
        assert agg["source"] == "computed"
        np.testing.assert_allclose(agg["delta_z_mean"], ref.aggregates()["delta_z_mean"])


def test_partial_archive(partial_archive):
    with va.open_archive(str(partial_archive)) as a:
        assert a.partial
        assert a.counts == {"pending": 1, "running": 1, "done": 5, "failed": 1, "reserved": 0}
        assert a.partial_label() == "PARTIAL: 5 of 8 cases done"
        agg = a.aggregates()
        assert agg["source"] == "computed"  # the stored ones count 2 done everywhere
        gi = a.case("grid_index")
        st = np.array(PARTIAL_STATUS)
        for g in range(a.grid_points):
            assert agg["done"][g] == np.count_nonzero((gi == g) & (st == 2))
            assert agg["failed"][g] == np.count_nonzero((gi == g) & (st == 3))
        assert np.isnan(agg["delta_z_sem"][1]) and agg["delta_z_n"][1] == 1  # cases 2 (running), 3 (done)
        fails = a.failures()
        assert [f["case"] for f in fails] == [4] and fails[0]["reason"] == PARTIAL_REASON
        assert [(u["case"], u["status"]) for u in a.unfinished()] == [(2, "running"), (5, "pending")]


def test_snapshot_archive(snapshot_archive):
    with va.open_archive(str(snapshot_archive)) as a:
        assert a.axes == [] and a.n_cases == 1 and a.grid_points == 1
        assert a.snapshot_frames >= 2 and a.sub_particles == 1000
        assert a.grid_label(0) == "Γ=5, ω=3, Dc=30"
        x = a.case_row("snapshot_x", 0)
        assert x.shape == (a.snapshot_frames, 1000) and np.all(np.isfinite(x))
        assert [r["kind"] for r in a.runs()] == ["run"]


@pytest.mark.parametrize("kind", ["missing", "text", "foreign", "wrong_format", "newer"])
def test_reader_refuses_bad_files(bad_files, kind):
    path, fragment = bad_files[kind]
    with pytest.raises(va.ArchiveError, match=fragment):
        va.open_archive(str(path))


def test_reader_refuses_directory(tmp_path):
    with pytest.raises(va.ArchiveError, match="directory"):
        va.open_archive(str(tmp_path))


def test_student_p_matches_textbook_values():
    # t = 2.776 at 4 dof and 2.228 at 10 dof are the two-sided 5 % points; t = 0 is p = 1.
    assert abs(va.student_two_sided_p(2.776445, 4) - 0.05) < 1e-6
    assert abs(va.student_two_sided_p(2.228139, 10) - 0.05) < 1e-6
    assert va.student_two_sided_p(0.0, 6) == 1.0
    assert va.student_two_sided_p(float("inf"), 6) == 0.0
