"""Boolean and string axis values: /grid/params stores their index in the axis, and the
reader gives them back as the campaign wrote them. The no-tube point of a
`tube.columns = [true, false]` axis once read as "with the tube" (index 1), which
swapped the tube and its control in docs/RESULTS.md; the physics below tells the
two apart independently of any label."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import SCENE, SHORT, sweep
from vibrobed.archive import open_archive
from vibrobed.studies import paper_results

CAMPAIGN = f"""\
[campaign]
name = "axis_values"
scene = "{SCENE}"
replicas = 1
seed = 77
output = "axes.h5"

[set]
{chr(10).join(f'"{k}" = {v}' for k, v in SHORT.items())}
"scene.measurements" = ["delta_z", "flow", "monitors", "tube_force"]

[axes]
"tube.columns" = [true, false]
"tube.walls" = ["flat", "discs"]
"""


@pytest.fixture(scope="module")
def axes_archive(vibrobed, work):
    return sweep(vibrobed, work / "axis_values", "axes", CAMPAIGN)


def test_values_come_back_as_written(axes_archive):
    with open_archive(str(axes_archive)) as a:
        assert a.axis_values("tube.columns") == [True, False]
        assert a.axis_values("tube.walls") == ["flat", "discs"]
        values = [a.grid_values(g) for g in range(a.grid_points)]
        assert values == [{"tube.columns": c, "tube.walls": w} for c in (True, False) for w in ("flat", "discs")]
        # the stored numbers are the indices
        assert [a.grid_dict(g)["tube.columns"] for g in range(a.grid_points)] == [0.0, 0.0, 1.0, 1.0]
        assert a.grid_label(2) == "tube.columns=false, tube.walls=flat"


def test_the_decoded_values_are_the_physics(axes_archive):
    """Without the tube no grain touches a column; flat columns carry no vertical force on their faces."""
    with open_archive(str(axes_archive)) as a:
        normal = np.asarray(a.case("tube_force_n_outer"), dtype=float)
        vertical = np.asarray(a.case("tube_force_z_inner"), dtype=float)
        for g in range(a.grid_points):
            (c,) = a.cases_of(g)
            v = a.grid_values(g)
            if v["tube.columns"]:
                assert normal[c] > 0, v  # the bed presses on the tube
            else:
                assert normal[c] == 0 and vertical[c] == 0, v
            if v["tube.columns"] and v["tube.walls"] == "flat":
                assert vertical[c] == 0, v


def test_paper_results_reads_the_control_as_the_control(axes_archive, tmp_path):
    points = paper_results.summarise(axes_archive, tmp_path / "no_quick_numbers.json")["points"]
    assert [p["tube"] for p in points] == [True, True, False, False]
