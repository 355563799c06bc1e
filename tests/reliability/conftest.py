"""Fixtures of the reliability tests (bad input, broken archives, kill -9 chaos).

ctest sets VIBROBED (the binary), VIBROBED_SOURCE_DIR and the MPI settings of
tools/env.sh. By hand:

    source tools/env.sh
    VIBROBED=build-rel/src/app/vibrobed /usr/bin/python3 -m pytest -q -m "not long" tests/reliability
    VIBROBED=build-rel/src/app/vibrobed /usr/bin/python3 -m pytest -q -s -m long tests/reliability   # the 20-kill chaos

The helpers live in reliability_helpers.py (imported by the test modules), on
top of tests/common/vibrobed_testlib.py (shared with tests/app).
"""


import pytest

import reliability_helpers as rh


def pytest_configure(config):
    config.addinivalue_line("markers", "long: the long chaos run (ctest -L long: long.chaos)")


@pytest.fixture(autouse=True)
def _no_stray_jobs():
    """Whatever a test leaves running (after a failure) is killed, so it cannot touch later tests' files."""
    yield
    rh.kill_stray_jobs()


@pytest.fixture(scope="session")
def shared_dir(tmp_path_factory):
    return tmp_path_factory.mktemp("shared")


@pytest.fixture(scope="session")
def chaos_campaign(shared_dir):
    return rh.write_campaign(shared_dir)


@pytest.fixture(scope="session")
def reference(shared_dir, chaos_campaign):
    """One uninterrupted sweep of the 12-case campaign with mpirun -n 3: what every interrupted run must equal."""
    archive = shared_dir / "reference.h5"
    r = rh.vibrobed("sweep", chaos_campaign, "--out", archive, cwd=shared_dir, ranks=3)
    assert r.code == rh.EXIT_DONE, r
    status, _ = rh.case_status(archive)
    assert list(status) == [rh.DONE] * rh.CASES
    rh.REFERENCE_SECONDS.append(r.seconds)
    return archive
