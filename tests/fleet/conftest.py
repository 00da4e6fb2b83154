"""A real two-worker LocalCluster and a small simulated fleet, shared by the fleet tests."""

from __future__ import annotations

import pytest

distributed = pytest.importorskip("distributed")


@pytest.fixture(scope="session")
def client():
    """Two worker processes of one thread each (as on the 2-core CI machine); shut down after.

    One cluster per test session (per xdist worker): its start (a scheduler and two worker
    processes importing rplik) cost about as much as the tests that use it, once per module.
    The tests release what they submit (``test_workers_keep_nothing_after_a_run`` checks).
    """
    cluster = distributed.LocalCluster(
        n_workers=2, processes=True, threads_per_worker=1, dashboard_address=":0"
    )
    with distributed.Client(cluster) as c:
        yield c
    cluster.close()


@pytest.fixture(scope="session")
def fleet_dir(tmp_path_factory):
    """8 short simulated robots (1,500 rows each): robot 2 has a worn axis, robot 5 a payload."""
    from rplik.fleet import simulate_fleet

    folder = tmp_path_factory.mktemp("fleet") / "logs"
    manifest = simulate_fleet(
        folder, 8, seed=3, duration=15.0, faults={2: "worn-axis", 5: "wrong-payload"}
    )
    return folder, manifest
