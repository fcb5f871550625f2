"""Transducer.fmu driving MpsCrack.fmu: a co-simulation master with fmpy.

A tone burst of voltage drives the Butterworth-Van Dyke transducer model;
at every communication point its face displacement becomes the top-face
displacement of MpsCrack in direct drive mode (drive.mode = 2), with the
face velocity as the input derivative, so MpsCrack interpolates the drive
linearly inside each step. The coupling is one-way (the specimen's load is
part of the transducer's R1) and explicit: both FMUs step from t to t + h
with the values of t.

Sign: face.x is positive out of the transducer, into the specimen; on the
top face of MpsCrack that is -x3, so drive.amplitude = -face.x.

    python examples/python/couple.py --out out/couple            # small scene, with and without the crack
    python examples/python/couple.py --out out/couple --paper    # the paper's scene (slow)

writes waveform.png, spectrum.png and couple.csv in --out and prints the
levels at 2 f0 and 3 f0 relative to f0 of the probe signal.
"""

import argparse
import csv
import sys
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

ROOT = Path(__file__).resolve().parents[2]
FMU_DIR = ROOT / "target" / "fmu"

# A small scene at the paper's resolution (l0 = 0.25 mm carries 2 and 3 MHz;
# coarser lattices cut them off): a 20 mm x 30 mm plate, 9,801 particles,
# the 2 mm crack in the middle, the second probe 5 mm below it. The wave
# front reaches that probe after 20 mm / 3.07 mm/us = 6.5 us.
SMALL_SCENE = {
    "mesh.spacing": 0.25e-3,
    "geometry.width": 0.02,
    "geometry.height": 0.03,
    "drive.width": 0.02,
    "drive.x1": 0.01,
    "crack.x1": 0.01,
    "crack.x3": 0.015,
    "probe.x1": 0.01,
    "probe.x3": 0.0,
    "probe2.x1": 0.01,
    "probe2.x3": 0.01,
    # The internal step at most the 10 ns communication step (8.5 ns at
    # Courant 0.3), so the drive follows the transducer at every exchange;
    # crack.penalty keeps the default contact stiffness at that step.
    "solver.courant": 0.3,
    "crack.penalty": 0.1,
    # The paper's eq. (6) (formulation 1), at which the coupling's and the
    # sweep's figures in docs/transducer.md were measured; the FMU's
    # defaults are formulation 3. The state's precision is the default
    # (single): its effect on these records is far below the figures'
    # digits (docs/accuracy-speed.md, "Single precision").
    "solver.formulation": 1,
}
SMALL_STOP_TIME = 16e-6


class Slave:
    """An FMU2Slave with its value references by name."""

    def __init__(self, path, name):
        self.md = read_model_description(str(path))
        self.dir = extract(str(path))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.types = {v.name: v.type for v in self.md.modelVariables}
        self.fmu = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=self.dir,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        self.fmu.instantiate()

    def start(self, start_values, start_time=0.0):
        self.fmu.setupExperiment(startTime=start_time)
        self.fmu.enterInitializationMode()
        for name, value in start_values.items():
            kind = self.types[name]
            if kind == "Real":
                self.fmu.setReal([self.vr[name]], [float(value)])
            elif kind == "Integer":
                self.fmu.setInteger([self.vr[name]], [int(value)])
            elif kind == "Boolean":
                self.fmu.setBoolean([self.vr[name]], [bool(value)])
            else:
                self.fmu.setString([self.vr[name]], [str(value)])
        self.fmu.exitInitializationMode()

    def get(self, *names):
        return self.fmu.getReal([self.vr[n] for n in names])

    def reset(self):
        self.fmu.reset()

    def close(self):
        # After run_coupled's reset the instance is back in Instantiated,
        # where fmi2Terminate is not allowed; freeing is.
        self.fmu.freeInstance()


def burst(t, volts, f0, cycles):
    """The drive voltage and its derivative: `cycles` cycles of a sine."""
    on = (t >= 0) & (t <= cycles / f0)
    w = 2 * np.pi * f0
    return np.where(on, volts * np.sin(w * t), 0.0), np.where(on, volts * w * np.cos(w * t), 0.0)


def run_coupled(transducer, mpscrack, scene, stop_time, step=1e-8, volts=10.0, f0=1e6,
                cycles=5, transducer_values=None, outputs=("probe.u3", "probe2.u3"),
                two_way=False, on_exchange=None, derivatives=True):
    """One coupled run on two instantiated `Slave`s (reset afterwards, so
    they can be reused). Returns the times and a dict of the recorded
    signals: the voltage, the transducer's face.x, face.v, source.current
    and bvd.motionalCurrent, MpsCrack's drive.force and the MpsCrack
    `outputs`. With `two_way` the plate's reaction on the driven face
    (drive.force, positive when the plate pushes the face back out) is the
    transducer's load.force at each communication point: the plate loads
    the transmitter instead of a load folded into R1. `on_exchange(k, t,
    rec)`, if given, is called at every communication point k (time t)
    once rec holds its values, before the two FMUs step: a master for a
    further FMU downstream of MpsCrack (pitch_catch.py's receiver) reads
    rec[...][k], sets its inputs and steps it there (and only reads at the
    last point, k = len(rec["voltage"]) - 1). Without `derivatives` the
    master sets no input derivatives (every exchange a zero-order hold, as
    an SSP importer runs the system)."""
    transducer.start(transducer_values or {})
    mpscrack.start({**scene, "drive.mode": 2})
    td, mp = transducer.fmu, mpscrack.fmu
    v_in = transducer.vr["source.voltage"]
    v_td = [transducer.vr[n] for n in ("face.x", "face.v", "source.current",
                                       "bvd.motionalCurrent")]
    v_load = transducer.vr["load.force"]
    v_drive = mpscrack.vr["drive.amplitude"]
    v_out = [mpscrack.vr[n] for n in ("drive.force", *outputs)]
    n = int(round(stop_time / step))
    times = np.arange(n + 1) * step
    volt, dvolt = burst(times, volts, f0, cycles)
    names = ("face.x", "face.v", "source.current", "bvd.motionalCurrent")
    rec = {name: np.empty(n + 1) for name in ("voltage", *names, "drive.force", *outputs)}
    for k, t in enumerate(times):
        x, v, *_ = values = td.getReal(v_td)
        for name, value in zip(names, values):
            rec[name][k] = value
        rec["voltage"][k] = volt[k]
        force, *rest = mp.getReal(v_out)
        rec["drive.force"][k] = force
        for name, value in zip(outputs, rest):
            rec[name][k] = value
        if on_exchange is not None:
            on_exchange(k, t, rec)
        if k == n:
            break
        td.setReal([v_in], [volt[k]])
        if derivatives:
            td.setRealInputDerivatives([v_in], [1], [dvolt[k]])
        if two_way:
            td.setReal([v_load], [force])
        mp.setReal([v_drive], [-x])
        if derivatives:
            mp.setRealInputDerivatives([v_drive], [1], [-v])
        td.doStep(currentCommunicationPoint=t, communicationStepSize=step)
        mp.doStep(currentCommunicationPoint=t, communicationStepSize=step)
    transducer.reset()
    mpscrack.reset()
    return times, rec


def level_db(t, x, f, f0):
    """Level at exactly f relative to f0 of the unwindowed record [dB] (the
    DTFT, as the engine's analysis and the fmpy tests compute it)."""
    def amp(freq):
        return abs(np.exp(-2j * np.pi * freq * t) @ x)
    return 20 * np.log10(amp(f) / amp(f0))


def harmonics(t, x, f0=1e6):
    return level_db(t, x, 2 * f0, f0), level_db(t, x, 3 * f0, f0)


def plot(out, t, cases, probe, f0=1e6):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    first = next(iter(cases.values()))
    ax[0].plot(t * 1e6, first["voltage"], color="k", lw=0.8)
    ax[0].set_ylabel("source voltage [V]")
    ax0b = ax[0].twinx()
    ax0b.plot(t * 1e6, first["face.x"] * 1e9, color="tab:orange", lw=1.0)
    ax0b.set_ylabel("face.x [nm]", color="tab:orange")
    for label, rec in cases.items():
        ax[1].plot(t * 1e6, rec[probe] * 1e9, lw=0.9, label=label)
    ax[1].set_xlabel("time [us]")
    ax[1].set_ylabel(f"{probe} [nm]")
    ax[1].legend()
    fig.tight_layout()
    fig.savefig(out / "waveform.png", dpi=120)

    fig, ax = plt.subplots(figsize=(8, 4))
    freqs = np.linspace(0.05e6, 4e6, 800)
    for label, rec in cases.items():
        x = rec[probe]
        spec = np.abs(np.exp(-2j * np.pi * np.outer(freqs, t)) @ x)
        ref = abs(np.exp(-2j * np.pi * f0 * t) @ x)
        ax.plot(freqs / 1e6, 20 * np.log10(spec / ref + 1e-300), lw=0.9, label=label)
    for k in (2, 3):
        ax.axvline(k * f0 / 1e6, color="grey", lw=0.5, ls="--")
    ax.set_ylim(-100, 10)
    ax.set_xlabel("frequency [MHz]")
    ax.set_ylabel(f"{probe}, dB re f0")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "spectrum.png", dpi=120)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--transducer", default=str(FMU_DIR / "Transducer.fmu"))
    p.add_argument("--mpscrack", default=str(FMU_DIR / "MpsCrack.fmu"))
    p.add_argument("--out", required=True, type=Path)
    p.add_argument("--paper", action="store_true", help="the paper's scene (default: the small scene)")
    p.add_argument("--volts", type=float, default=10.0, help="burst amplitude [V]")
    p.add_argument("--step", type=float, default=1e-8, help="communication step [s]")
    p.add_argument("--stop-time", type=float, default=None)
    p.add_argument("--probe", default="probe2.u3")
    p.add_argument("--two-way", action="store_true",
                   help="feed MpsCrack's drive.force back into the transducer's load.force")
    a = p.parse_args(argv)
    scene = {} if a.paper else dict(SMALL_SCENE)
    stop = a.stop_time or (40.5e-6 if a.paper else SMALL_STOP_TIME)
    a.out.mkdir(parents=True, exist_ok=True)
    td = Slave(a.transducer, "transducer")
    mp = Slave(a.mpscrack, "mpscrack")
    cases = {}
    for label, crack in (("with crack", True), ("without crack", False)):
        t, rec = run_coupled(td, mp, {**scene, "crack.enabled": crack}, stop, a.step, a.volts,
                             two_way=a.two_way)
        cases[label] = rec
        h2, h3 = harmonics(t, rec[a.probe])
        print(f"{label}: {a.probe} peak {np.max(np.abs(rec[a.probe])):.3e} m, "
              f"2f0 {h2:.1f} dB, 3f0 {h3:.1f} dB (re f0)")
    td.close()
    mp.close()
    with open(a.out / "couple.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["time", "voltage", "face.x", *(f"{a.probe} ({k})" for k in cases)])
        first = cases["with crack"]
        for k in range(len(t)):
            w.writerow([t[k], first["voltage"][k], first["face.x"][k], *(c[a.probe][k] for c in cases.values())])
    plot(a.out, t, cases, a.probe)
    print(f"wrote {a.out / 'waveform.png'}, {a.out / 'spectrum.png'}, {a.out / 'couple.csv'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
