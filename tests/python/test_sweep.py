"""The dask.distributed sweep of examples/python/sweep_dask.py on a
LocalCluster of two worker processes against the same cases run here one
after the other."""

import os
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "examples" / "python"))
import sweep_dask  # noqa: E402

MPSCRACK = Path(os.environ.get("MPSCRACK_FMU", ROOT / "target" / "fmu" / "MpsCrack.fmu"))


def test_sweep_on_a_local_cluster_equals_sequential_runs(tmp_path):
    """Goal: a sweep on two workers gives exactly what sequential runs give,
    each worker reusing one FMU instance through fmi2Reset.

    Setup: crack length 1 and 2 mm x drive amplitude 10 and 20 nm on the
    small scene (burst mode, 16 us, communication step 20 ns), on a
    LocalCluster with two worker processes of one thread each. Reference:
    the same four cases run in this process on one reused instance.
    Tolerance: equal (the engine is deterministic); at most two instances
    on the cluster, each used for more than one case.
    """
    if not MPSCRACK.exists():
        pytest.fail(f"{MPSCRACK} is missing: run `cargo run --profile tool -p fmu -- build` first")
    from dask.distributed import Client, LocalCluster

    cases = sweep_dask.cases([1e-3, 2e-3], [1e-8, 2e-8])
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, Client(cluster) as client:
        rows = sweep_dask.run_sweep(client, MPSCRACK, cases)
    seq = [sweep_dask.simulate_case(str(MPSCRACK), c) for c in cases]
    key = ("crack.length", "drive.amplitude", "h2_db", "h3_db", "peak_m")
    assert [[r[k] for k in key] for r in rows] == [[r[k] for k in key] for r in seq]
    instances = {r["instance"] for r in rows}
    assert len(instances) <= 2
    assert max(r["uses"] for r in rows) >= 2, rows
    assert seq[-1]["uses"] == 4, "the sequential runs reuse one instance"
    # The crack's length shows in the 2nd harmonic; the linearised engine is
    # positively homogeneous, so the amplitude does not.
    assert abs(rows[2]["h2_db"] - rows[0]["h2_db"]) > 3
    assert abs(rows[1]["h2_db"] - rows[0]["h2_db"]) < 1e-3
    sweep_dask.write_csv(tmp_path / "sweep.csv", rows)
    sweep_dask.plot(tmp_path / "sweep.png", rows)
    assert len((tmp_path / "sweep.csv").read_text().splitlines()) == 5
