"""A parameter study of MpsCrack.fmu on a dask.distributed cluster.

Sweeps crack length x drive amplitude (burst mode) on the small scene of
couple.py and records the levels of the 2nd and 3rd harmonics of the probe
signal relative to f0. Each worker thread instantiates MpsCrack.fmu once
and reuses that instance for all its cases through fmi2Reset.

    python examples/python/sweep_dask.py --out out/sweep                 # a LocalCluster (2 workers)
    python examples/python/sweep_dask.py --out out/sweep --scheduler tcp://host:8786

writes sweep.csv and sweep.png (2nd harmonic level against crack length,
one line per amplitude) in --out. With --scheduler the workers must reach
the FMU at the given path (a shared file system); this script and couple.py
are sent to them with Client.upload_file.
"""

import argparse
import csv
import itertools
import sys
import threading
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from couple import FMU_DIR, SMALL_SCENE, SMALL_STOP_TIME, Slave, harmonics  # noqa: E402

# One MpsCrack instance per (FMU path, thread) of a process: FMI 2.0 forbids
# concurrent calls on one instance, and a dask worker may run several
# threads. The instance counts its uses so the tests can see the reuse.
_INSTANCES = {}
_LOCK = threading.Lock()


def _instance(fmu_path):
    key = (str(fmu_path), threading.get_ident())
    with _LOCK:
        inst = _INSTANCES.get(key)
        if inst is None:
            inst = Slave(fmu_path, f"mpscrack-{len(_INSTANCES)}")
            inst.uses = 0
            _INSTANCES[key] = inst
    return inst


def simulate_case(fmu_path, params, stop_time=SMALL_STOP_TIME, step=2e-8, probe="probe2.u3"):
    """One case on this thread's instance (reset afterwards). Returns the
    parameters, the harmonic levels [dB re f0], the peak [m] and which
    instance ran it."""
    s = _instance(fmu_path)
    s.start({**SMALL_SCENE, "solver.threads": 1, **params})
    vr = s.vr[probe]
    n = int(round(stop_time / step))
    x = np.empty(n + 1)
    x[0] = s.fmu.getReal([vr])[0]
    for k in range(n):
        s.fmu.doStep(currentCommunicationPoint=k * step, communicationStepSize=step)
        x[k + 1] = s.fmu.getReal([vr])[0]
    s.reset()
    s.uses += 1
    t = np.arange(n + 1) * step
    h2, h3 = harmonics(t, x)
    return {
        **params,
        "h2_db": float(h2),
        "h3_db": float(h3),
        "peak_m": float(np.max(np.abs(x))),
        "instance": f"{threading.current_thread().name}/{id(s):x}",
        "uses": s.uses,
    }


def cases(lengths, amplitudes):
    return [
        {"crack.length": float(length), "drive.amplitude": float(a)}
        for length, a in itertools.product(lengths, amplitudes)
    ]


def run_sweep(client, fmu_path, params_list, **kw):
    """The cases on the cluster of `client`, in the order of `params_list`."""
    for f in ("couple.py", "sweep_dask.py"):
        client.upload_file(str(HERE / f))
    # By reference to the module (not to __main__ when run as a script), so
    # the workers run their own imported copy with its instance cache.
    from sweep_dask import simulate_case as task

    futures = [client.submit(task, str(fmu_path), p, pure=False, **kw) for p in params_list]
    return client.gather(futures)


def write_csv(path, rows):
    keys = [k for k in rows[0] if k not in ("instance", "uses")]
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(keys)
        for r in rows:
            w.writerow([r[k] for k in keys])


def plot(path, rows):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4))
    for a in sorted({r["drive.amplitude"] for r in rows}):
        sel = sorted((r for r in rows if r["drive.amplitude"] == a), key=lambda r: r["crack.length"])
        ax.plot([r["crack.length"] * 1e3 for r in sel], [r["h2_db"] for r in sel], "o-",
                label=f"drive {a * 1e9:g} nm")
    ax.set_xlabel("crack length [mm]")
    ax.set_ylabel("2nd harmonic at probe 2 [dB re f0]")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--fmu", default=str(FMU_DIR / "MpsCrack.fmu"))
    p.add_argument("--out", required=True, type=Path)
    p.add_argument("--scheduler", default=None, help="address of an existing dask scheduler")
    p.add_argument("--workers", type=int, default=2, help="LocalCluster worker processes")
    p.add_argument("--lengths", type=float, nargs="+", default=[0.5e-3, 1e-3, 2e-3, 3e-3, 4e-3])
    p.add_argument("--amplitudes", type=float, nargs="+", default=[5e-9, 1e-8, 2e-8])
    a = p.parse_args(argv)
    from dask.distributed import Client, LocalCluster

    a.out.mkdir(parents=True, exist_ok=True)
    if a.scheduler:
        client = Client(a.scheduler)
        cluster = None
    else:
        cluster = LocalCluster(n_workers=a.workers, threads_per_worker=1, processes=True)
        client = Client(cluster)
    try:
        rows = run_sweep(client, a.fmu, cases(a.lengths, a.amplitudes))
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    for r in rows:
        print(f"crack {r['crack.length'] * 1e3:.2f} mm, drive {r['drive.amplitude']:.1e} m: "
              f"2f0 {r['h2_db']:.1f} dB, 3f0 {r['h3_db']:.1f} dB ({r['instance']}, use {r['uses']})")
    write_csv(a.out / "sweep.csv", rows)
    plot(a.out / "sweep.png", rows)
    print(f"wrote {a.out / 'sweep.csv'}, {a.out / 'sweep.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
