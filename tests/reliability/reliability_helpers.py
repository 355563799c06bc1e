"""Helpers of the reliability tests: the 12-case campaign, on top of what the
Python suites share (tests/common/vibrobed_testlib.py: processes killed as a
whole, archive comparisons, status)."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "common"))

from vibrobed_testlib import *  # noqa: E402,F401,F403 (the tests use them as rh.NAME)
from vibrobed_testlib import SCENE, SOURCE_DIR  # noqa: E402

BAD_INPUTS = SOURCE_DIR / "tests" / "bad_inputs"

CASES = 12  # 2 x 2 grid points x 3 replicas
REFERENCE_SECONDS = []  # wall time of the reference sweep (the chaos test scales its kill moments by it)


def campaign_text(name="chaos", output=None):
    """The campaign of the chaos test: 12 cases of about a second each."""
    out = f'output = "{output}"\n' if output else ""
    return f"""[campaign]
name = "{name}"
scene = "{SCENE}"
replicas = 3
seed = 20260101
{out}
[set]
"run.periods" = 4.0
"run.transient_periods" = 1
"init.drag_time" = 10.0
"init.free_settle_time" = 5.0

[axes]
"drive.gamma" = [5.0, 7.0]
"tube.dc" = [30.0, 18.0]
"""


def write_campaign(directory, name="chaos", output=None):
    path = Path(directory) / f"{name}.toml"
    path.write_text(campaign_text(name, output))
    return path
