"""Every shipped scene and campaign runs to completion at its own settings,
shortened only in length (fewer periods, the settling in a fifth of the steps,
one pre-shake period, one point of each axis): a shipped file that fails at its
defaults is a defect (the no-tube control once did, on a torn-strain threshold
set in the other scene only). The settling keeps its full time: cut short, it
left grains falling into the pre-shake, which tore one (docs/PREPARATION.md
shows that the fifth of the steps prepares the same bed)."""

import tomllib
from pathlib import Path

import h5py
import pytest

from vibrobed_app_tests import EXIT_DONE, SOURCE_DIR, vibrobed

SCENES = sorted((SOURCE_DIR / "campaigns" / "scenes").glob("*.toml"))
CAMPAIGNS = sorted((SOURCE_DIR / "campaigns").glob("*.toml"))
SHORTER = {"run.periods": 3.0, "run.transient_periods": 1, "init.settle_dt_factor": 5.0}
PRESHAKE = {"init.preshake_periods": 1}  # where the scene has a pre-shake, one period of it runs


def has_preshake(scene: Path) -> bool:
    return "preshake_periods" in scene.read_text()


def test_every_shipped_file_is_covered():
    assert {p.name for p in SCENES} >= {"maeno1995.toml", "maeno1995_notube.toml", "settle.toml", "discs.toml"}
    assert {p.name for p in CAMPAIGNS} >= {"maeno1995.toml", "quick.toml", "regression.toml"}


@pytest.mark.parametrize("scene", SCENES, ids=lambda p: p.stem)
def test_shipped_scene_runs_to_completion(scene, tmp_path):
    args = ["run", scene, "--json"]
    for key, value in SHORTER.items():
        args += ["--set", f"{key}={value}"]
    for key, value in (PRESHAKE if has_preshake(scene) else {}).items():
        args += ["--set", f"{key}={value}"]
    r = vibrobed(*args, cwd=tmp_path)
    assert r.code == EXIT_DONE, r
    assert '"status":"done"' in r.out, r


def toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f'"{k}" = {toml_value(x)}' for k, x in v.items()) + " }"
    return repr(v)


def shortened(campaign: Path, out_dir: Path) -> Path:
    """The campaign with its scene path made absolute, SHORTER (and PRESHAKE where the scene
    pre-shakes) in [set] or, for a key that is an axis, as its one value; the first value of every
    other axis, and at most 2 replicas."""
    c = tomllib.loads(campaign.read_text())
    c["campaign"]["scene"] = str((campaign.parent / c["campaign"]["scene"]).resolve())
    if "replicas" in c["campaign"]:
        c["campaign"]["replicas"] = min(2, c["campaign"]["replicas"])
    if "adaptive" in c:
        c["adaptive"].update(min_replicas=2, max_replicas=2)
    shorter = SHORTER | (PRESHAKE if has_preshake(Path(c["campaign"]["scene"])) else {})
    axes = c.get("axes", {})
    c["axes"] = {k: [shorter[k]] if k in shorter else v[:1] for k, v in axes.items()}
    c.setdefault("set", {}).update({k: v for k, v in shorter.items() if k not in axes})
    overrides = c.pop("override", [])
    lines = []
    for section in ("campaign", "set", "axes", "adaptive"):
        if section in c:
            lines.append(f"[{section}]")
            lines += [f'"{k}" = {toml_value(v)}' if section != "campaign" else f"{k} = {toml_value(v)}"
                      for k, v in c[section].items()]
    for o in overrides:
        # Overrides may lengthen their cases again; keep them, but no longer than SHORTER.
        o["set"] = {**o.get("set", {}), **{k: v for k, v in shorter.items() if k in o.get("set", {})}}
        # An override of a value no longer on the axis is refused: keep only those still matching.
        if all(c["axes"].get(k, [v])[0] == v for k, v in o["where"].items()):
            lines += ["[[override]]", f"where = {toml_value(o['where'])}", f"set = {toml_value(o['set'])}"]
    path = out_dir / campaign.name
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.mark.parametrize("campaign", CAMPAIGNS, ids=lambda p: p.stem)
def test_shipped_campaign_runs_to_completion(campaign, tmp_path):
    short = shortened(campaign, tmp_path)
    archive = tmp_path / "out.h5"
    r = vibrobed("sweep", short, "--out", archive, cwd=tmp_path, ranks=3)
    assert r.code == EXIT_DONE, f"{short.read_text()}\n{r}"
    with h5py.File(archive, "r") as f:
        status = f["cases/status"][()]
    assert set(status) <= {2, 4}, status  # done, or reserved by an adaptive campaign
