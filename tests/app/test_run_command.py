"""vibrobed run SCENE: one case, its JSON summary, its one-case archive, its input errors."""

import json
import math
import signal
import time

import h5py
import numpy as np
import pytest

from vibrobed_app_tests import (DONE, EXIT_BAD_INPUT, EXIT_RESUMABLE, SCENE, Job, mpi_args, sha256, status_json,
                                vibrobed)

SHORT = ["--set", "run.periods=3", "--set", "run.transient_periods=1", "--set", "init.drag_time=5", "--set", "init.preshake_periods=0",
         "--set", "init.free_settle_time=2"]
JSON_KEYS = {"status", "reason", "steps", "wall_s", "sub_particle_steps_per_s", "monitors", "final_kinetic_energy",
             "delta_z_mean", "delta_z_sem", "initial_delta_z", "I", "I_per_period"}


@pytest.fixture(scope="module")
def one_case(tmp_path_factory):
    """One short case run with --json --out (no mpirun: run is serial)."""
    directory = tmp_path_factory.mktemp("run")
    out = directory / "case.h5"
    r = vibrobed("run", SCENE, *SHORT, "--seed", 42, "--json", "--out", out, cwd=directory)
    return r, out, directory


def as_float(value):
    return math.nan if value is None else float(value)


def same_double(a, b):
    return np.float64(a).tobytes() == np.float64(b).tobytes()


def test_run_json_is_one_line_with_the_summary_keys(one_case):
    r, _, _ = one_case
    assert r.code == 0, r
    lines = r.out.splitlines()
    assert len(lines) == 1, r.out
    summary = json.loads(lines[0])
    assert JSON_KEYS <= set(summary), JSON_KEYS - set(summary)
    assert summary["status"] == "done" and summary["reason"] == ""
    assert summary["seed"] == 42
    # 3 periods of T = 2 pi / 3 at dt ~ 1e-3.
    assert summary["steps"] == 3 * round(2 * math.pi / 3 / 1e-3)
    assert summary["wall_s"] > 0 and summary["sub_particle_steps_per_s"] > 0
    assert summary["window_periods"] == 2
    assert math.isfinite(summary["delta_z_mean"]) and math.isfinite(summary["initial_delta_z"])
    assert summary["I"] >= 0 and summary["I_per_period"] == pytest.approx(summary["I"] / 2)
    # The noise floor of I (docs/STATISTICS.md 6): one 2-period block, so no floor yet, but the walk bound.
    assert summary["I_noise_floor"] is None and summary["I_excess"] is None
    assert summary["I_noise_walk"] > 0
    monitors = summary["monitors"]
    assert 0 <= monitors["folded_fraction"] <= 1 and monitors["containment_per_period"] >= 0
    assert set(monitors["max_overlap"]) == {"c_c", "c_r", "r_r", "c_v", "r_v", "plate"}
    assert {"max_spring_strain", "containment_activations", "max_grains_outside", "neighbour_builds"} <= set(monitors)


def test_run_json_echoes_the_parameters(one_case):
    r, _, _ = one_case
    params = json.loads(r.out)["params"]
    # Every --set as given, and the physics values the case ran with.
    assert params["set"] == {"run.periods": "3", "run.transient_periods": "1", "init.drag_time": "5",
                             "init.free_settle_time": "2", "init.preshake_periods": "0", "run.seed": "42"}
    assert params["run"]["periods"] == 3 and params["run"]["transient_periods"] == 1 and params["run"]["seed"] == 42
    assert params["drive"]["gamma"] == 5 and params["drive"]["omega"] == 3  # the scene's own
    assert params["tube"]["enabled"] and params["tube"]["dc"] == 30 and params["grains"]["count"] == 200


def test_run_out_writes_a_one_case_archive(one_case):
    r, out, directory = one_case
    assert r.code == 0, r
    summary = json.loads(r.out)
    st = vibrobed("status", out, cwd=directory)
    assert st.code == 0, st
    assert "1 cases" in st.out and "(complete, 1 of 1 grid points flagged)" in st.out, st.out
    s = status_json(out, directory)
    assert s["cases"] == 1 and s["done"] == 1 and s["complete"]
    with h5py.File(out, "r") as f:
        c = f["cases"]
        assert c["status"][0] == DONE
        # The archive's row and the JSON are the same numbers, bit for bit.
        for key in ("delta_z_mean", "delta_z_sem", "initial_delta_z", "z_outside_mean", "I", "I_per_period",
                    "final_kinetic_energy", "dt", "wall_s", "timed_wall_s", "sub_particle_steps_per_s"):
            assert same_double(c[key][0], as_float(summary[key])), (key, c[key][0], summary[key])
        for key in ("steps", "settle_steps", "fail_step", "window_periods"):
            assert int(c[key][0]) == summary[key], key
        assert f"{int(c['state_hash'][0]):016x}" == summary["state_hash"]
        assert int(c["seed"][0]) == 42
        series = c["delta_z"][0]
        assert series.shape == (3,) and np.all(np.isfinite(series))
        # delta_z is z_inside - z_outside at every strobe, and its window mean is delta_z_mean.
        assert np.allclose(series, c["z_inside"][0] - c["z_outside"][0], rtol=0, atol=1e-12)
        assert np.isclose(np.mean(series[1:]), summary["delta_z_mean"], rtol=0, atol=1e-12)
        assert same_double(f["aggregates/delta_z_mean"][0], as_float(summary["delta_z_mean"]))
        monitors = summary["monitors"]
        for k, name in enumerate(("c_c", "c_r", "r_r", "c_v", "r_v", "plate")):
            assert same_double(c["max_overlap"][0][k], monitors["max_overlap"][name]), name
        assert int(c["neighbour_builds"][0]) == monitors["neighbour_builds"]
        assert [k.decode() for k in f["runs/kind"][()]] == ["run"]


def test_run_out_refuses_an_existing_file(one_case):
    _, out, directory = one_case
    digest = sha256(out)
    r = vibrobed("run", SCENE, *SHORT, "--out", out, cwd=directory)
    assert r.code == EXIT_BAD_INPUT, r
    assert "already exists" in r.err, r
    assert sha256(out) == digest


@pytest.mark.parametrize("override, key, reason", [
    ("run.dtt=0.001", "run.dt", "unknown key"),                # a typo: suggests run.dt
    ("drive.gamm=5", "drive.gamma", "unknown key"),
    ("run.dt=0.05", "run.dt", "stability limit"),              # above the stability limit
    ("grains.count=two", "grains.count", ""),                  # wrong type
    ("run.periods", "run.periods", "section.key=value"),       # no '='
])
def test_run_bad_input_exits_2_naming_file_and_key(override, key, reason, tmp_path):
    r = vibrobed("run", SCENE, "--set", override, "--json", "--out", tmp_path / "never.h5", cwd=tmp_path)
    assert r.code == EXIT_BAD_INPUT, r
    assert r.out == "", "no JSON line for a case that never ran"
    message = r.err.strip()
    assert str(SCENE) in message and f"'{key}" in message, message
    assert reason in message, message
    assert not (tmp_path / "never.h5").exists()


def test_run_missing_scene_file(tmp_path):
    r = vibrobed("run", tmp_path / "nope.toml", cwd=tmp_path)
    assert r.code == EXIT_BAD_INPUT, r
    assert "nope.toml" in r.err and "cannot open" in r.err, r


def test_run_out_with_a_seed_override_stays_resumable(tmp_path):
    """--set run.seed=N goes into the campaign's seed, not its [set] (a campaign refuses run.seed there):
    the archive's own campaign text must still parse for resume and rerun."""
    out = tmp_path / "seeded.h5"
    r = vibrobed("run", SCENE, *SHORT, "--set", "run.seed=5", "--out", out, cwd=tmp_path)
    assert r.code == 0, r
    with h5py.File(out, "r") as f:
        text = f["provenance/campaign_text"][()]
    text = text.decode() if isinstance(text, bytes) else str(text)
    assert "run.seed" not in text and "seed = 5" in text, text
    resumed = vibrobed("resume", out, cwd=tmp_path)
    assert resumed.code == 0, resumed
    assert "no longer parses" not in resumed.err, resumed


# Row values that measure the machine, not the case: wall clocks, rates and the checksum over them.
TIMING = {"cases/start_time", "cases/end_time", "cases/wall_s", "cases/timed_wall_s", "cases/sub_particle_steps_per_s",
          "cases/profile_s", "cases/row_checksum", "attempts/start_time", "attempts/end_time", "attempts/wall_s",
          "attempts/write_s", "runs/start_time", "runs/end_time", "runs/setup_s", "runs/finalise_s",
          "runs/scheduler_busy_s"}


def datasets(f):
    found = {}
    f.visititems(lambda name, obj: found.__setitem__(name, obj) if isinstance(obj, h5py.Dataset) else None)
    return found


def test_run_out_writes_the_archive_of_the_equivalent_one_case_sweep(one_case):
    """One path from case to archive row: `run --out` is the sweep of its one-case campaign, so the sweep of the
    same campaign written by hand (the scene, the --set values, case_seed = the --seed) gives the same layout, the
    same datasets and, but for the clocks and the runs' kind and command, the same values."""
    r, out, directory = one_case
    assert r.code == 0, r
    pairs = [SHORT[k + 1].split("=", 1) for k in range(0, len(SHORT), 2)]
    campaign = directory / "equivalent.toml"
    campaign.write_text(f'[campaign]\nname = "maeno1995"\nscene = "{SCENE}"\nreplicas = 1\nseed = 42\ncase_seed = 42\n'
                        "[set]\n" + "".join(f'"{k}" = {v}\n' for k, v in pairs))
    swept = directory / "swept.h5"
    s = vibrobed("sweep", campaign, "--out", swept, cwd=directory)
    assert s.code == 0, s
    with h5py.File(out, "r") as ran, h5py.File(swept, "r") as sw:
        assert dict(ran.attrs) == dict(sw.attrs)
        a, b = datasets(ran), datasets(sw)
        assert sorted(a) == sorted(b)
        for name in a:  # the campaign texts differ, and so the length of their string type
            same_type = name == "provenance/campaign_text" or a[name].dtype == b[name].dtype
            assert a[name].shape == b[name].shape and same_type, name
        assert [k.decode() for k in sw["runs/kind"][()]] == ["sweep"]
        different = {n for n in a if n not in TIMING and a[n][()].tobytes() != b[n][()].tobytes()}
        assert different == {"runs/kind", "runs/command", "provenance/campaign_text"}, different
        assert int(ran["cases/state_hash"][0]) == int(sw["cases/state_hash"][0])


def test_run_out_stopped_by_ctrl_c_is_resumed_to_the_same_case(tmp_path):
    """A one-case sweep stops as a sweep does, but at once (run has no --grace): the case is left pending, exit 75,
    and resume runs it to the state `run` without --out reaches."""
    longer = ["--set", "run.periods=40.0", "--set", "run.transient_periods=10", "--seed", 7]
    out = tmp_path / "stopped.h5"
    job = Job(mpi_args(None, "run", SCENE, *longer, "--json", "--out", out), cwd=tmp_path)
    deadline = time.monotonic() + 120
    while job.seen("settle") is None:  # the case has started
        assert job.process.poll() is None and time.monotonic() < deadline, job.wait()
        time.sleep(0.02)
    job.signal_all(signal.SIGINT)
    r = job.wait()
    assert r.code == EXIT_RESUMABLE and "vibrobed resume" in r.err and r.out == "", r
    s = status_json(out, tmp_path)
    assert s["cases"] == 1 and s["pending"] == 1 and not s["complete"], s
    resumed = vibrobed("resume", out, cwd=tmp_path)
    assert resumed.code == 0, resumed
    plain = vibrobed("run", SCENE, *longer, "--json", cwd=tmp_path)
    assert plain.code == 0, plain
    with h5py.File(out, "r") as f:
        assert f"{int(f['cases/state_hash'][0]):016x}" == json.loads(plain.out)["state_hash"]
        assert [k.decode() for k in f["runs/kind"][()]] == ["run", "resume"]
