"""A case that cannot run is recorded as failed without stopping the others; rerun
replaces exactly the selected cases' rows and recomputes the aggregates."""

import shutil

import h5py
import numpy as np
import pytest

from vibrobed_app_tests import (CASES, DONE, EXIT_BAD_INPUT, EXIT_DONE, EXIT_SOME_FAILED, FAILED, FAILING_CASES, SUPERSEDED,
                      TIMING_COLUMNS, grid_campaign_text, read_group, same_bits, sha256, status_json, used_attempts,
                      vibrobed)


def test_forced_failure_is_recorded_and_the_rest_finish(failing_archive, reference):
    archive, sweep = failing_archive
    assert sweep.code == EXIT_SOME_FAILED, sweep
    with h5py.File(archive, "r") as f:
        status = f["cases/status"][()]
        reasons = [r.decode() for r in f["cases/reason"][()]]
        agg_done, agg_failed = f["aggregates/done"][()], f["aggregates/failed"][()]
    for c in range(CASES):
        if c in FAILING_CASES:
            assert status[c] == FAILED
            assert "run.dt" in reasons[c] and "stability limit" in reasons[c], reasons[c]
        else:
            assert status[c] == DONE, (c, reasons[c])
            assert reasons[c] == ""
    assert list(agg_done) == [2, 2, 2, 0] and list(agg_failed) == [0, 0, 0, 2]
    # The other cases are the reference's cases (the seed depends on the campaign seed and case id only).
    got, want = read_group(archive, "cases"), read_group(reference, "cases")
    for name in want:
        if name in TIMING_COLUMNS or name in ("status", "reason"):
            continue
        for c in range(CASES):
            if c not in FAILING_CASES:
                assert same_bits(got[name][c], want[name][c]), (name, c)
    ids, outcomes, _, attempt_reasons = used_attempts(archive)
    assert sorted(int(c) for c, o in zip(ids, outcomes) if o == FAILED) == FAILING_CASES

    st = vibrobed("status", archive, cwd=archive.parent)
    assert st.code == 0, st
    # Complete, but not hiding its red flags: 2 replicas are too few for a test anywhere (few_replicas).
    assert "2 failed" in st.out and "(complete, 4 of 4 grid points flagged, 2 cases failed)" in st.out, st.out
    assert "failures by reason" in st.out and "R few_replicas" in st.out, st.out
    section = st.out.split("failures by parameter", 1)
    assert len(section) == 2, st.out
    failures = section[1].split("aggregates", 1)[0]
    assert "drive.gamma=7 tube.dc=18: 2 failed" in failures, st.out
    for c in FAILING_CASES:
        assert f"case {c}:" in failures and "run.dt" in failures
    assert "drive.gamma=5" not in failures
    s = status_json(archive, archive.parent)
    assert s["failed"] == 2 and s["done"] == 6 and s["complete"]
    assert s["aggregates"][3]["failed"] == 2 and s["aggregates"][3]["params"] == [7, 18]
    assert s["axes"] == ["drive.gamma", "tube.dc"] and s["aggregates"][3]["point"] == {"drive.gamma": 7, "tube.dc": 18}
    assert s["aggregates"][3]["failure_fraction"] == 1 and "failures" in s["aggregates"][3]["flags"]
    assert len(s["failures"]) == 2 and sum(s["failure_reasons"].values()) == 2
    assert all("stability limit" in reason for reason in s["failure_reasons"]), s["failure_reasons"]
    assert s["state"] == "complete, 4 of 4 grid points flagged, 2 cases failed" and s["reserved"] == 0


def test_rerun_one_case_changes_only_its_rows(reference, tmp_path):
    archive = tmp_path / "rerun.h5"
    shutil.copyfile(reference, archive)
    case = 5
    with h5py.File(archive, "r+") as f:  # spoil the aggregates: the rerun must recompute them
        for name in f["aggregates"]:
            ds = f["aggregates"][name]
            ds[...] = np.full(ds.shape, -7, dtype=ds.dtype)
    before = read_group(archive, "cases")

    r = vibrobed("rerun", archive, "--case", case, cwd=tmp_path, ranks=3)
    assert r.code == EXIT_DONE, r
    assert f"1 of {CASES} cases to run" in r.err, r

    after = read_group(archive, "cases")
    assert sorted(after) == sorted(before)
    for name in before:
        for row in range(CASES):
            if row != case:
                assert same_bits(after[name][row], before[name][row]), f"rerun of case {case} changed {name}[{row}]"
            elif name not in TIMING_COLUMNS:
                # Same seed, same binary: the case comes out bit for bit the same.
                assert same_bits(after[name][row], before[name][row]), f"rerun changed {name}[{case}]"
    assert after["start_time"][case] > before["end_time"][case], "case was not actually rerun"
    # The aggregates were recomputed from the case rows: equal to the reference's again.
    spoiled_away = read_group(archive, "aggregates")
    for name, value in read_group(reference, "aggregates").items():
        assert same_bits(spoiled_away[name], value), f"aggregates/{name} not recomputed: {spoiled_away[name]}"

    ids, outcomes, run_rows, _ = used_attempts(archive)
    assert len(ids) == CASES + 1
    first = [k for k, c in enumerate(ids) if c == case]
    assert [outcomes[k] for k in first] == [SUPERSEDED, DONE]
    assert [run_rows[k] for k in first] == [0, 1]
    assert all(o == DONE for k, o in enumerate(outcomes) if ids[k] != case)
    with h5py.File(archive, "r") as f:
        assert [k.decode() for k in f["runs/kind"][()]] == ["sweep", "rerun"]
        assert list(f["runs/exit_code"][()]) == [EXIT_DONE, EXIT_DONE]


def test_rerun_failed_fails_the_same_cases_again(failing_archive, tmp_path):
    source, _ = failing_archive
    archive = tmp_path / "failing.h5"
    shutil.copyfile(source, archive)
    before = read_group(archive, "cases")
    r = vibrobed("rerun", archive, "--failed", cwd=tmp_path, ranks=3)
    assert r.code == EXIT_SOME_FAILED, r
    assert f"{len(FAILING_CASES)} of {CASES} cases to run" in r.err, r
    after = read_group(archive, "cases")
    assert list(after["status"]) == list(before["status"])
    for c in range(CASES):
        if c in FAILING_CASES:
            # The same failure; only the origin at the end of the message differs (the
            # campaign is now read from the archive's provenance, not from its file).
            reason = after["reason"][c].decode()
            assert "key 'run.dt': time step too large" in reason and "stability limit" in reason, reason
            assert reason[:120] == before["reason"][c].decode()[:120]
        else:
            assert after["reason"][c] == before["reason"][c] == b""
    for c in FAILING_CASES:
        assert after["start_time"][c] > before["start_time"][c]  # really rerun
    ids, outcomes, run_rows, _ = used_attempts(archive)
    rerun = sorted(int(c) for c, run in zip(ids, run_rows) if run == 1)
    assert rerun == FAILING_CASES
    # Failed attempts are kept as failed (only done attempts are superseded).
    assert sorted(int(c) for c, o in zip(ids, outcomes) if o == FAILED) == sorted(FAILING_CASES * 2)
    with h5py.File(archive, "r") as f:
        assert list(f["aggregates/failed"][()]) == [0, 0, 0, 2]


def test_rerun_where_selects_exactly_one_grid_point(reference, tmp_path):
    archive = tmp_path / "where.h5"
    shutil.copyfile(reference, archive)
    r = vibrobed("rerun", archive, "--where", "gamma==7 && dc==18", cwd=tmp_path, ranks=3)
    assert r.code == EXIT_DONE, r
    assert f"2 of {CASES} cases to run" in r.err, r
    ids, outcomes, run_rows, _ = used_attempts(archive)
    assert sorted(int(c) for c, run in zip(ids, run_rows) if run == 1) == [6, 7]  # both replicas of (7, 18)
    assert sorted(int(c) for c, o in zip(ids, outcomes) if o == SUPERSEDED) == [6, 7]
    for name, value in read_group(reference, "cases").items():
        if name not in TIMING_COLUMNS:
            assert same_bits(read_group(archive, "cases")[name], value), name


@pytest.mark.parametrize("expression, message", [
    ("gamma=7", "expected one of =="),
    ("gama==7", "unknown variable 'gama'"),
    ("gamma==7 &&", "expected a name or a number"),
    ("gamma==seven", "'seven' is not a number"),
    ("", "empty expression"),
])
def test_rerun_bad_where_is_refused(expression, message, reference, tmp_path):
    archive = tmp_path / "bad_where.h5"
    shutil.copyfile(reference, archive)
    digest = sha256(archive)
    r = vibrobed("rerun", archive, "--where", expression, cwd=tmp_path, ranks=2)
    assert r.code == EXIT_BAD_INPUT, r
    assert "--where" in r.err and message in r.err, r
    assert sha256(archive) == digest


def test_rerun_case_id_out_of_range_is_refused(reference, tmp_path):
    archive = tmp_path / "bad_case.h5"
    shutil.copyfile(reference, archive)
    digest = sha256(archive)
    r = vibrobed("rerun", archive, "--case", CASES, cwd=tmp_path, ranks=2)
    assert r.code == EXIT_BAD_INPUT, r
    assert f"case id {CASES} is not in the archive" in r.err, r
    assert sha256(archive) == digest


def test_rerun_without_selection_is_refused(reference, tmp_path):
    archive = tmp_path / "no_selection.h5"
    shutil.copyfile(reference, archive)
    digest = sha256(archive)
    r = vibrobed("rerun", archive, cwd=tmp_path, ranks=2)
    assert r.code == EXIT_BAD_INPUT, r
    assert "--failed, --case" in r.err, r
    assert sha256(archive) == digest


# A boolean and a string axis: /grid/params stores each value's index in its axis, which status
# once printed as the value (tube.columns=1 for false) and --where demanded.
TEXT_AXES = '"tube.columns" = [true, false]\n"tube.walls" = ["discs", "flat"]\n'


@pytest.fixture(scope="module")
def text_axes_archive(tmp_path_factory):
    directory = tmp_path_factory.mktemp("text_axes")
    text = grid_campaign_text("text_axes", 1).replace('"drive.gamma" = [5.0, 7.0]\n"tube.dc" = [30.0, 18.0]\n',
                                                      TEXT_AXES)
    assert TEXT_AXES in text
    campaign = directory / "text_axes.toml"
    campaign.write_text(text)
    archive = directory / "text_axes.h5"
    r = vibrobed("sweep", campaign, "--out", archive, cwd=directory, ranks=2)
    assert r.code == EXIT_DONE, r
    return archive


def test_status_shows_boolean_and_string_axis_values_as_written(text_axes_archive, tmp_path):
    with h5py.File(text_axes_archive, "r") as f:
        assert f["grid/params"][()].tolist() == [[0, 0], [0, 1], [1, 0], [1, 1]]  # stored as indices
    st = vibrobed("status", text_axes_archive, cwd=tmp_path)
    assert st.code == EXIT_DONE, st
    for label in ("tube.columns=true tube.walls=discs", "tube.columns=false tube.walls=flat"):
        assert label in st.out, st.out
    assert "tube.columns=1" not in st.out and "tube.columns=0" not in st.out, st.out
    s = status_json(text_axes_archive, tmp_path)
    assert s["aggregates"][2]["point"] == {"tube.columns": 1, "tube.walls": 0}  # unchanged for readers
    assert s["aggregates"][2]["point_text"] == {"tube.columns": "false", "tube.walls": "discs"}


@pytest.mark.parametrize("expression, cases", [
    ("tube.columns==false", [2, 3]),
    ('columns==true && walls=="flat"', [1]),
    ("tube.walls!=flat", [0, 2]),
])
def test_rerun_where_matches_boolean_and_string_axes_by_value(expression, cases, text_axes_archive, tmp_path):
    archive = tmp_path / "text_where.h5"
    shutil.copyfile(text_axes_archive, archive)
    r = vibrobed("rerun", archive, "--where", expression, cwd=tmp_path, ranks=2)
    assert r.code == EXIT_DONE, r
    ids, _, run_rows, _ = used_attempts(archive)
    assert sorted(int(c) for c, run in zip(ids, run_rows) if run == 1) == cases


@pytest.mark.parametrize("expression, message", [
    ("tube.columns==maybe", "'maybe' is not a value of tube.columns (values: true, false)"),
    ("tube.columns==1", "'1' is not a value of tube.columns"),
    ('tube.walls=="round"', "'round' is not a value of tube.walls (values: discs, flat)"),
    ("tube.walls<flat", "compares only with == or !="),
])
def test_rerun_where_refuses_a_value_not_in_a_text_axis(expression, message, text_axes_archive, tmp_path):
    archive = tmp_path / "text_bad_where.h5"
    shutil.copyfile(text_axes_archive, archive)
    digest = sha256(archive)
    r = vibrobed("rerun", archive, "--where", expression, cwd=tmp_path, ranks=2)
    assert r.code == EXIT_BAD_INPUT, r
    assert message in r.err, r
    assert sha256(archive) == digest
