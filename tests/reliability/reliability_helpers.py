"""Helpers of the reliability tests: the 12-case campaign, on top of what the
Python suites share (tests/common/vibrobed_testlib.py: processes killed as a
whole, archive comparisons, status)."""

# vibrobed_testlib is tests/common/vibrobed_testlib.py (on the path by tests/pytest.ini).
from vibrobed_testlib import *  # noqa: E402,F401,F403 (the tests use them as rh.NAME)
from vibrobed_testlib import SOURCE_DIR, write_grid_campaign  # noqa: E402

BAD_INPUTS = SOURCE_DIR / "tests" / "bad_inputs"

CASES = 12  # 2 x 2 grid points x 3 replicas
REFERENCE_SECONDS = []  # wall time of the reference sweep (the chaos test scales its kill moments by it)


def write_campaign(directory, name="chaos", output=None):
    """The campaign of the chaos test: 12 cases of about a second each."""
    return write_grid_campaign(directory, name, replicas=3, output=output)
