"""Fixtures of the campaign integration tests (real mpirun, real archives): the
8-case campaign, its reference archive, progress polling. Processes and archive
comparisons come from tests/common/vibrobed_testlib.py, shared with tests/reliability.

ctest sets VIBROBED (the binary) and VIBROBED_SOURCE_DIR plus the MPI settings of
tools/env.sh. By hand:

    source tools/env.sh
    VIBROBED=build/src/app/vibrobed /usr/bin/python3 -m pytest -q tests/app
"""

import sys
import time

import pytest

# The test modules import these helpers as `vibrobed_app_tests`, not `conftest`: the
# name `conftest` is ambiguous when pytest collects another test directory with
# its own conftest.py (tests/tools) in the same session.
sys.modules.setdefault("vibrobed_app_tests", sys.modules[__name__])

# vibrobed_testlib is tests/common/vibrobed_testlib.py (on the path by tests/pytest.ini).
from vibrobed_testlib import *  # noqa: E402,F401,F403 (the test modules import them from here)
from vibrobed_testlib import TIMEOUT, kill_stray_jobs, status_json, write_grid_campaign  # noqa: E402

CASES = 8  # 2 x 2 grid points x 2 replicas


FAILING_OVERRIDE = """
[[override]]
where = { "drive.gamma" = 7.0, "tube.dc" = 18.0 }
set = { "run.dt" = 0.05 }
"""
# Cases of that grid point (grid index 3, replicas 0 and 1).
FAILING_CASES = [6, 7]


def write_campaign(directory, name="tiny", extra=""):
    """The tiny campaign of these tests: 8 cases of well under a second each."""
    return write_grid_campaign(directory, name, replicas=2, extra=extra)


@pytest.fixture(autouse=True)
def _no_stray_jobs():
    """Whatever a test leaves running (after a failure) is killed, so it cannot touch later tests' files."""
    yield
    kill_stray_jobs()


def wait_for_progress(job, archive, cwd, min_done=2, timeout=TIMEOUT):
    """Polls `vibrobed status` until >= min_done cases are done and some are still pending."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        assert job.process.poll() is None, f"the job ended early: {job.wait()}"
        s = status_json(archive, cwd)
        if s is not None and s["done"] >= min_done:
            assert s["pending"] >= 1, f"the campaign got too far before the test could interrupt it: {s}"
            return s
        time.sleep(0.05)
    raise AssertionError(f"no progress in {archive} within {timeout} s")


# ---------------------------------------------------------------- shared archives

@pytest.fixture(scope="session")
def shared_dir(tmp_path_factory):
    return tmp_path_factory.mktemp("shared")


@pytest.fixture(scope="session")
def reference(shared_dir):
    """One uninterrupted run of the tiny campaign (mpirun -n 3), shared by every test that compares results."""
    campaign = write_campaign(shared_dir)
    archive = shared_dir / "reference.h5"
    r = vibrobed("sweep", campaign, "--out", archive, cwd=shared_dir, ranks=3)
    assert r.code == EXIT_DONE, r
    status, _ = case_status(archive)
    assert list(status) == [DONE] * CASES
    return archive


@pytest.fixture(scope="session")
def failing_archive(shared_dir):
    """The tiny campaign with one grid point forced to fail (dt above the stability limit), and its sweep's result."""
    campaign = write_campaign(shared_dir, name="failing", extra=FAILING_OVERRIDE)
    archive = shared_dir / "failing.h5"
    r = vibrobed("sweep", campaign, "--out", archive, cwd=shared_dir, ranks=3)
    return archive, r


@pytest.fixture
def campaign(tmp_path):
    return write_campaign(tmp_path)
