"""Refusals of a vibrobed started without mpirun (an Open MPI singleton).

A singleton's MPI_Init forks its own orted and starts progress threads; their
teardown in MPI_Finalize raced under load (a segfault after the refusal's line,
exit 139, about 1 run in 30). A command that refuses its input therefore does
so before MPI_Init (src/app/main.cpp, the Preflight* checks of runner.hpp):

- every refusal exits 2 with one line, run after run;
- it starts no Open MPI at all: with TMPDIR a regular file, where a
  singleton's MPI_Init cannot create its session directory and fails with a
  multi-line report, the refusal is still its one line."""

import pytest

import reliability_helpers as rh

RUNS = 20  # refused runs in the repeated test, cycling through the refusals (about 0.1 s each)


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    d = tmp_path_factory.mktemp("singleton")
    (d / "malformed.toml").write_text('name = "x"\n[set\n')
    (d / "not_an_archive.h5").write_text("plain text, not HDF5\n")
    campaign = rh.write_campaign(d, name="refused", output=str(d / "missing_dir" / "out.h5"))
    one = d / "one.h5"  # a real archive of one case, for rerun's own refusals
    r = rh.vibrobed("run", rh.SCENE, "--set", "run.periods=1", "--set", "run.transient_periods=0", "--out", one,
                    cwd=d)
    assert r.code == rh.EXIT_DONE, r
    return d, campaign, one


def refusals(d, campaign, one):
    """(arguments, a word the one line must contain): refusals of every command that initialises MPI."""
    return [
        (["sweep", d / "malformed.toml", "--out", d / "a.h5"], "malformed.toml:2"),
        (["sweep", campaign], "missing_dir"),
        (["sweep", campaign, "--out", d / "b.h5", "--grace", "-5"], "--grace"),
        (["resume", d / "missing.h5"], "does not exist"),
        (["resume", d / "not_an_archive.h5"], "not_an_archive.h5"),
        (["rerun", d / "not_an_archive.h5", "--failed"], "not_an_archive.h5"),
        (["rerun", one, "--case", "99"], "case id 99"),
        (["rerun", one, "--where", "bogus==1"], "bogus"),
        (["extend", d / "missing.h5", campaign], "missing.h5"),
        (["extend", one, d / "malformed.toml"], "malformed.toml"),
        (["run", rh.SCENE, "--set", "drive.omega=1e308"], "drive.omega"),
    ]


def singleton_env(tmpdir):
    """Its own TMPDIR, where a singleton's MPI_Init would create Open MPI's session directory."""
    return {"TMPDIR": str(tmpdir)}


def test_refusals_start_no_mpi(inputs, tmp_path):
    d, campaign, one = inputs
    blocked = tmp_path / "not_a_directory"  # MPI_Init: "A call to mkdir was unable to create the desired directory"
    blocked.write_text("")
    for args, word in refusals(d, campaign, one):
        r = rh.vibrobed(*args, cwd=d, env=singleton_env(blocked), timeout=60)
        lines = r.err.splitlines()
        assert r.code == rh.EXIT_BAD_INPUT and len(lines) == 1, f"{args}: MPI was initialised: {r}"
        assert lines[0].startswith("vibrobed: ") and word in lines[0], r


def test_refusals_repeated(inputs, tmp_path):
    d, campaign, one = inputs
    cases = refusals(d, campaign, one)
    codes = []
    for k in range(RUNS):
        args, word = cases[k % len(cases)]
        r = rh.vibrobed(*args, cwd=d, env=singleton_env(tmp_path), timeout=60)
        codes.append(r.code)
        lines = r.err.splitlines()
        assert r.code == rh.EXIT_BAD_INPUT and len(lines) == 1 and word in lines[0], (k, r)
    assert codes == [rh.EXIT_BAD_INPUT] * RUNS


def test_accepted_singleton_still_runs(inputs):
    """The pre-flight refuses only what the command would refuse: a good resume and status still exit 0."""
    d, _, one = inputs
    r = rh.vibrobed("resume", one, cwd=d)
    assert r.code == rh.EXIT_DONE, r
    r = rh.vibrobed("status", one, cwd=d)
    assert r.code == rh.EXIT_DONE, r
