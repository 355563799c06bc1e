"""Every malformed file of tests/bad_inputs/ through the command line: exit code 2,
one line on stderr naming the file, the line and the key (as its `# expect:`,
`# key:` and `# <-- error` comments say), and the --out path untouched: neither
created (with no .partial or .lock beside it) nor, if it existed, altered.

Scene files go through `vibrobed run FILE --out X` and, as the base scene of a
campaign, through `vibrobed sweep`; campaign files through `vibrobed sweep FILE
--out X`, some of them also under `mpirun -n 2`."""

import os
from pathlib import Path

import pytest

import reliability_helpers as rh

FILES = sorted(p.name for p in rh.BAD_INPUTS.glob("*.toml"))
CAMPAIGNS = [f for f in FILES if f.startswith("campaign_")]
SCENES = [f for f in FILES if not f.startswith("campaign_")]
# Campaign files also run under mpirun -n 2 (every rank parses; rank 0 alone reports).
UNDER_MPIRUN = ["campaign_syntax_error.toml", "campaign_missing_scene.toml", "campaign_where_value_not_in_axis.toml",
                "campaign_deep_set.toml", "campaign_grid_2_to_the_64.toml", "campaign_axis_seed.toml"]
KNOWN_BYTES = bytes(range(256)) * 16  # what a pre-existing --out file holds


def expectation(path):
    """(expect, key, line) of a bad input, as tests/scene/bad_inputs_test.cpp reads them."""
    expect, key, line = "", "", 0
    for number, text in enumerate(Path(path).read_text().splitlines(), start=1):
        if text.startswith("# expect:"):
            expect = text[len("# expect:"):].strip()
        if text.startswith("# key:"):
            key = text[len("# key:"):].strip()
        if "# <-- error" in text:
            line = number
    assert expect and line, f"{path} lacks '# expect:' or a '# <-- error' line"
    return expect, key, line


def assert_clear_message(r, named_file, expect, key, line):
    assert r.code == rh.EXIT_BAD_INPUT, r
    lines = r.vibrobed_lines()
    assert len(lines) == 1, f"want one vibrobed line on stderr: {r}"
    if r.args[0] != "mpirun":  # mpirun adds its own banner; a singleton prints nothing else
        assert r.err.strip() == lines[0], r
    message = lines[0]
    assert f"{named_file}:{line}: " in message, f"file and line {line} not named: {message}"
    if key:
        assert f"key '{key}'" in message, f"key {key} not named: {message}"
    assert expect in message, f"'{expect}' not in: {message}"
    assert r.out == "", r
    return message


def check_untouched(out, existed):
    if existed:
        assert out.read_bytes() == KNOWN_BYTES, f"{out} was altered"
    else:
        assert not out.exists(), f"{out} was created"
    left = rh.sidecars(out)
    assert not left, f"left next to {out}: {left}"


def listing(directory):
    return sorted(p.name for p in Path(directory).iterdir())


def run_bad(args_for, tmp_path, ranks=None, variants=(False, True)):
    """Runs the command twice: --out new (must not appear) and --out existing (must not change)."""
    results = []
    inputs_before = listing(rh.BAD_INPUTS)
    for existed in variants:
        work = tmp_path / ("existing" if existed else "new")
        work.mkdir()
        out = work / "out.h5"
        if existed:
            out.write_bytes(KNOWN_BYTES)
            os.utime(out, (1_000_000_000, 1_000_000_000))
        r = rh.vibrobed(*args_for(out), cwd=work, ranks=ranks, timeout=120)
        check_untouched(out, existed)
        if existed:
            assert out.stat().st_mtime == 1_000_000_000, f"{out} was touched"
        assert listing(work) == (["out.h5"] if existed else []), listing(work)
        results.append(r)
    assert listing(rh.BAD_INPUTS) == inputs_before, "files appeared next to the bad inputs"
    return results


def test_the_corpus_is_all_here():
    assert len(FILES) >= 94 and len(CAMPAIGNS) >= 33 and len(SCENES) >= 61, (len(FILES), FILES)


@pytest.mark.parametrize("name", SCENES)
def test_bad_scene_with_run(name, tmp_path):
    path = rh.BAD_INPUTS / name
    expect, key, line = expectation(path)
    for r in run_bad(lambda out: ["run", path, "--out", out], tmp_path):
        assert_clear_message(r, path, expect, key, line)


@pytest.mark.parametrize("name", SCENES)
def test_bad_scene_as_campaign_base(name, tmp_path):
    """The same scene as the base scene of a campaign: the message names the scene file."""
    path = rh.BAD_INPUTS / name
    expect, key, line = expectation(path)
    campaign = tmp_path / "uses_bad_scene.toml"
    campaign.write_text(f'[campaign]\nname = "bad_base"\nscene = "{path}"\nreplicas = 2\n'
                        f'[axes]\n"drive.gamma" = [5.0, 7.0]\n')
    for r in run_bad(lambda out: ["sweep", campaign, "--out", out], tmp_path, variants=(False,)):
        assert_clear_message(r, path, expect, key, line)


@pytest.mark.parametrize("name", CAMPAIGNS)
def test_bad_campaign_with_sweep(name, tmp_path):
    path = rh.BAD_INPUTS / name
    expect, key, line = expectation(path)
    for r in run_bad(lambda out: ["sweep", path, "--out", out], tmp_path):
        assert_clear_message(r, path, expect, key, line)
        assert "sweep of" not in r.err, f"work started: {r}"


@pytest.mark.parametrize("name", UNDER_MPIRUN)
def test_bad_campaign_under_mpirun(name, tmp_path):
    path = rh.BAD_INPUTS / name
    expect, key, line = expectation(path)
    for r in run_bad(lambda out: ["sweep", path, "--out", out], tmp_path, ranks=2):
        assert_clear_message(r, path, expect, key, line)
        assert "sweep of" not in r.err, f"work started: {r}"


@pytest.mark.parametrize("name", ["campaign_unknown_key.toml", "campaign_axis_bad_value.toml"])
def test_bad_campaign_without_out_touches_nothing(name, tmp_path):
    """Without --out the archive would go to the campaign's own output path: nothing is made anywhere."""
    path = rh.BAD_INPUTS / name
    expect, key, line = expectation(path)
    inputs_before = listing(rh.BAD_INPUTS)
    r = rh.vibrobed("sweep", path, cwd=tmp_path, timeout=120)
    assert_clear_message(r, path, expect, key, line)
    assert listing(rh.BAD_INPUTS) == inputs_before and listing(tmp_path) == []
