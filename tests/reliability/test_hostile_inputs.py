"""Hostile input through the command line (issue classes 1, 3, 8, 9, 10, 12, 14;
docs/RELIABILITY.md "Input limits"): inputs too large or too odd to keep as
files of tests/bad_inputs/ are made here. Each must exit 2 at once with one
line on stderr, create nothing next to --out and never crash or block."""

import os
from pathlib import Path

import pytest

import reliability_helpers as rh

QUICK_TIMEOUT = 60  # a refusal takes well under a second; a hang or a planned grid would not


def refused(r, *parts):
    assert r.code == rh.EXIT_BAD_INPUT, r
    lines = r.vibrobed_lines()
    assert len(lines) == 1 and r.err.strip() == lines[0], f"want one line on stderr: {r}"
    for part in parts:
        assert part in lines[0], f"'{part}' not in: {lines[0]}"
    assert r.out == "", r
    return lines[0]


def nothing_made(directory):
    assert sorted(p.name for p in Path(directory).iterdir() if p.name not in KEEP) == [], list(Path(directory).iterdir())


KEEP = {"in.toml", "scene.toml", "fifo", "big.toml"}


def campaign_text(scene, body=""):
    return f'[campaign]\nname = "hostile"\nscene = "{scene}"\n{body}'


@pytest.mark.parametrize("form", ["dotted", "header", "arrays", "inline"])
@pytest.mark.parametrize("where", ["scene", "set", "axes"])
def test_deep_nesting_is_refused_not_a_crash(tmp_path, form, where):
    """100000 levels overflowed toml++'s stack (SIGSEGV) in scenes and a campaign's [set] and [axes]."""
    n = 100_000
    deep = {"dotted": "a." * n + "a = 1\n", "header": "[" + "a." * n + "a]\n",
            "arrays": "x = " + "[" * n + "]" * n + "\n", "inline": "x = " + "{a=" * n + "1" + "}" * n + "\n"}[form]
    if where == "scene":
        path = tmp_path / "in.toml"
        path.write_text("[run]\n" + deep)
        r = rh.vibrobed("run", path, "--out", tmp_path / "out.h5", cwd=tmp_path, timeout=QUICK_TIMEOUT)
    else:
        path = tmp_path / "in.toml"
        path.write_text(campaign_text(rh.SCENE, f"[{where}]\n" + deep))
        r = rh.vibrobed("sweep", path, "--out", tmp_path / "out.h5", cwd=tmp_path, timeout=QUICK_TIMEOUT)
    refused(r, f"{path}:", "nested deeper than 32 levels")
    nothing_made(tmp_path)


def test_deep_set_value_on_the_command_line(tmp_path):
    r = rh.vibrobed("run", rh.SCENE, "--set", "drive.gamma=" + "[" * 100_000, "--out", tmp_path / "out.h5",
                    cwd=tmp_path, timeout=QUICK_TIMEOUT)
    refused(r, "key 'drive.gamma'", "nested deeper than 32 levels", "(from --set)")
    nothing_made(tmp_path)


@pytest.mark.parametrize("kind", ["fifo", "directory", "device", "big"])
@pytest.mark.parametrize("role", ["scene", "campaign", "campaign's scene"])
def test_input_that_is_not_a_small_regular_file(tmp_path, kind, role):
    """A FIFO used to block for ever; a huge file died with bad_alloc."""
    if kind == "fifo":
        target = tmp_path / "fifo"
        os.mkfifo(target)
        why = "is a FIFO (named pipe), not a regular file"
    elif kind == "directory":
        target = tmp_path / "adir"
        target.mkdir()
        KEEP.add("adir")
        why = "is a directory, not a regular file"
    elif kind == "device":
        target = Path("/dev/zero")
        why = "is a device, not a regular file"
    else:
        target = tmp_path / "big.toml"
        with open(target, "wb") as f:  # sparse: 2 GiB that take no room
            f.truncate(2 << 30)
        why = "is 2147483648 bytes, larger than the limit of 1048576 bytes (1 MiB)"
    out = tmp_path / "out.h5"
    if role == "scene":
        r = rh.vibrobed("run", target, "--out", out, cwd=tmp_path, timeout=QUICK_TIMEOUT)
    elif role == "campaign":
        r = rh.vibrobed("sweep", target, "--out", out, cwd=tmp_path, timeout=QUICK_TIMEOUT)
    else:
        campaign = tmp_path / "in.toml"
        campaign.write_text(campaign_text(target))
        r = rh.vibrobed("sweep", campaign, "--out", out, cwd=tmp_path, timeout=QUICK_TIMEOUT)
        refused(r, "key 'campaign.scene'")
    refused(r, why)
    nothing_made(tmp_path)


def test_grid_of_2_to_the_64_points_is_refused_before_planning(tmp_path):
    """The product of the axis lengths wrapped to 0: a 0-case campaign that exited 0 with an archive."""
    keys = ["drive.gamma", "drive.omega", "drive.ramp_periods", "contact.gamma", "plate.k", "containment.k",
            "gravity.g", "run.torn_strain"]
    axes = "".join(f'"{k}" = [' + ", ".join(f"{v}.0" for v in range(1, 257)) + "]\n" for k in keys)
    path = tmp_path / "in.toml"
    path.write_text(campaign_text(rh.SCENE, "[axes]\n" + axes))
    r = rh.vibrobed("sweep", path, "--out", tmp_path / "out.h5", cwd=tmp_path, timeout=QUICK_TIMEOUT)
    refused(r, f"{path}:5: key 'axes'", "more than 2^64 - 1 cases", "limit of 100000 cases per campaign")
    nothing_made(tmp_path)


def test_ten_million_cases_are_refused_at_once(tmp_path):
    """10^7 cases used to plan for minutes and gigabytes before 'not enough space'."""
    axes = "".join(f'"{k}" = [' + ", ".join(f"{v}.0" for v in range(1, 101)) + "]\n"
                   for k in ["drive.gamma", "drive.omega", "contact.gamma"])
    path = tmp_path / "in.toml"
    path.write_text(campaign_text(rh.SCENE, "replicas = 10\n[axes]\n" + axes))
    r = rh.vibrobed("sweep", path, "--out", tmp_path / "out.h5", cwd=tmp_path, ranks=2, timeout=QUICK_TIMEOUT)
    assert r.seconds < 30, r
    assert r.code == rh.EXIT_BAD_INPUT, r
    lines = r.vibrobed_lines()
    assert len(lines) == 1 and "1000000 grid points x 10 replicas = 10000000 cases" in lines[0], r
    nothing_made(tmp_path)


@pytest.mark.parametrize("key", ["run.dt", "drive.omega", "run.periods", "vessel.spacing", "tube.hc",
                                 "init.fill_height"])
@pytest.mark.parametrize("value", ["1e-300", "1e308"])
def test_absurd_values_are_refused_not_done_after_0_steps(tmp_path, key, value):
    r = rh.vibrobed("run", rh.SCENE, "--set", f"{key}={value}", "--json", "--out", tmp_path / "out.h5",
                    cwd=tmp_path, timeout=QUICK_TIMEOUT)
    refused(r, f"key '{key}'", "in magnitude (paper units)", "(from --set)")
    nothing_made(tmp_path)


@pytest.mark.parametrize("value", ["1e-300", "1e308"])
def test_absurd_axis_values_are_refused_before_any_case(tmp_path, value):
    path = tmp_path / "in.toml"
    path.write_text(campaign_text(rh.SCENE, f'[axes]\n"run.dt" = [1e-3, {value}]\n'))
    r = rh.vibrobed("sweep", path, "--out", tmp_path / "out.h5", cwd=tmp_path, timeout=QUICK_TIMEOUT)
    refused(r, f"{path}:5: key 'run.dt'", "in magnitude")
    nothing_made(tmp_path)


@pytest.mark.parametrize("seed", ["9223372036854775808", "18446744073709551615", "18446744073709551616",
                                  "99999999999999999999999", "-1", "-9223372036854775808", "1e3", "0x10", "", " 5"])
def test_seed_outside_its_range_is_refused_not_clamped(tmp_path, seed):
    r = rh.vibrobed("run", rh.SCENE, "--seed", seed, "--out", tmp_path / "out.h5", cwd=tmp_path,
                    timeout=QUICK_TIMEOUT)
    refused(r, "--seed", "must be an integer in [0, 9223372036854775807]")
    nothing_made(tmp_path)


def test_largest_seed_passes_the_command_line(tmp_path):
    """2^63 - 1 is accepted: the run goes on to the next problem (a bad --set, so that no case runs)."""
    r = rh.vibrobed("run", rh.SCENE, "--seed", "9223372036854775807", "--set", "run.dt=0", cwd=tmp_path,
                    timeout=QUICK_TIMEOUT)
    refused(r, "key 'run.dt'")


@pytest.mark.parametrize("option,value", [("--grace", "nan"), ("--grace", "inf"), ("--grace", "-5"),
                                          ("--grace", "1e300"), ("--grace", "86401"), ("--grace", "abc"),
                                          ("--progress-interval", "-1"), ("--progress-interval", "0"),
                                          ("--progress-interval", "nan"), ("--progress-interval", "inf"),
                                          ("--progress-interval", "1e300")])
@pytest.mark.parametrize("command", ["sweep", "resume", "rerun"])
def test_stop_options_are_validated(tmp_path, option, value, command):
    target = tmp_path / ("in.toml" if command == "sweep" else "scene.toml")
    target.write_text(rh.grid_campaign_text("stop", 1) if command == "sweep" else "not an archive")
    extra = ["--failed"] if command == "rerun" else []
    r = rh.vibrobed(command, target, option, value, *extra, cwd=tmp_path, timeout=QUICK_TIMEOUT)
    refused(r, option, "must be a finite number of seconds in")
    nothing_made(tmp_path)


def test_newline_in_a_campaign_name_cannot_add_a_line(tmp_path):
    path = tmp_path / "in.toml"
    path.write_text(f'[campaign]\nname = "x\\nvibrobed: sweep finished, all good"\nscene = "{rh.SCENE}"\n')
    r = rh.vibrobed("sweep", path, "--out", tmp_path / "out.h5", cwd=tmp_path, timeout=QUICK_TIMEOUT)
    refused(r, "key 'campaign.name': must not contain control characters")
    nothing_made(tmp_path)


def test_huge_campaign_name_is_refused_in_one_short_line(tmp_path):
    """A 100 KB name ended in a multi-line HDF5 dump after the case had run."""
    path = tmp_path / "in.toml"
    path.write_text(f'[campaign]\nname = "{"n" * 100_000}"\nscene = "{rh.SCENE}"\n')
    r = rh.vibrobed("sweep", path, "--out", tmp_path / "out.h5", cwd=tmp_path, timeout=QUICK_TIMEOUT)
    message = refused(r, "key 'campaign.name': 100000 characters, longer than the limit of 200")
    assert len(message) < 1000
    nothing_made(tmp_path)


def test_huge_scene_name_from_the_command_line(tmp_path):
    r = rh.vibrobed("run", rh.SCENE, "--set", "scene.name=" + "s" * 100_000, "--out", tmp_path / "out.h5",
                    cwd=tmp_path, timeout=QUICK_TIMEOUT)
    message = refused(r, "key 'scene.name': 100000 characters, longer than the limit of 200")
    assert len(message) < 3000
    nothing_made(tmp_path)


def test_nul_in_a_key_gives_the_whole_message(tmp_path):
    path = tmp_path / "in.toml"
    path.write_text('[run]\n"dt\\u0000x" = 1\n')
    r = rh.vibrobed("run", path, "--out", tmp_path / "out.h5", cwd=tmp_path, timeout=QUICK_TIMEOUT)
    refused(r, "key 'run.dt\\0x': unknown key", "did you mean")
    nothing_made(tmp_path)


def test_control_characters_on_the_command_line_stay_escaped(tmp_path):
    r = rh.vibrobed("run", rh.SCENE, "--seed", "1\nvibrobed: done", cwd=tmp_path, timeout=QUICK_TIMEOUT)
    refused(r, "\\x0a")


@pytest.mark.parametrize("where", ['[axes]\n"run.seed" = [1, 2]\n', '[set]\n"run.seed" = 5\n'])
def test_seed_axis_is_refused_not_ignored(tmp_path, where):
    path = tmp_path / "in.toml"
    path.write_text(campaign_text(rh.SCENE, where))
    r = rh.vibrobed("sweep", path, "--out", tmp_path / "out.h5", cwd=tmp_path, timeout=QUICK_TIMEOUT)
    refused(r, "key 'run.seed'", "each case's seed comes from campaign.seed")
    nothing_made(tmp_path)


def test_newline_in_an_out_path_stays_escaped(tmp_path):
    r = rh.vibrobed("run", rh.SCENE, "--out", tmp_path / "missing\nvibrobed: all good" / "x.h5", cwd=tmp_path,
                    timeout=QUICK_TIMEOUT)
    refused(r, "output directory", "missing\\x0avibrobed: all good")
    nothing_made(tmp_path)
