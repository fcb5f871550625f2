"""Pitch-catch through FMI: voltage -> Transducer.fmu (transmit) ->
MpsCrack.fmu (direct drive) -> Transducer.fmu (receive) -> voltage.

A tone burst of voltage drives the transmitter on the top face (couple.py's
master, two-way: MpsCrack's drive.force loads the transmitter through
load.force); the free-surface velocity probe.v3 of probe A on the bottom
face (x3 = 0, below the crack) drives a second instance of Transducer.fmu
in receive mode (transducer.mode = 2) bonded there, whose bvd.voltage is
the received voltage. Probe A, not probe 2: the receiver model takes the
free-surface velocity (the blocked force Z_s A v_f on the bonded face), and
only probe A lies on a free surface; probe 2 is inside the plate.

Both transducers are the coupled transducer of docs/transducer.md ("R1 when
the load is coupled": N = 6.8 C/m, R1 = 20 Ohm of losses, the specimen's
load through the port: the plate's reaction for the transmitter, Z_s A for
the receiver) with the aperture drive.width x load.depth.

The receiver's input is the probe velocity at each communication point
with the backward difference of the last two as its derivative (MpsCrack
gives no output derivatives), so the receiver interpolates it linearly
within the step.

    python examples/python/pitch_catch.py --out out/pitch_catch

writes pitch_catch_waveform.png, pitch_catch_spectrum.png and
pitch_catch.csv in --out and prints, with and without the crack, the 2nd
and 3rd harmonic levels of the received voltage next to MpsCrack's own
probe.h2 / probe.h3 and the receiver's band-pass |H(k f0)| / |H(f0)|.
"""

import argparse
import csv
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import couple  # noqa: E402
from couple import FMU_DIR, SMALL_SCENE, Slave, level_db  # noqa: E402

# Both transducers: N and R1 of the coupled use (docs/transducer.md).
TRANSDUCER = {"bvd.forceFactor": 6.8, "bvd.R1": 20.0}
# To 28 us: the direct wave (at probe A from 9.8 us, 30 mm at 3.07 mm/us)
# and the transmitter's ring-down have passed, the first echo from the
# top face (at 29.3 us) has not arrived.
STOP_TIME = 28e-6
F0 = 1e6
# After the coupled run the receiver goes on alone with receive.velocity
# gated off (0) for this long: 12 loaded decay times 2 L1 / (R1 + Z_s A /
# N^2) = 1.7 us, so its voltage rings down to e^-12 and the received
# record is the response to the gated velocity (the record of [0,
# STOP_TIME]) as a whole: its spectrum is H times the velocity's.
RING_DOWN = 20e-6
# The receiver's parameters its transfer function needs.
RX_PARAMS = ("bvd.C0", "bvd.L1", "bvd.C1", "bvd.R1", "bvd.forceFactor",
             "receive.radiationResistance", "receive.resistance")


def receiver_values(scene, resistance=None):
    """The receiver's start values: receive mode, the transducer above, the
    aperture as wide as the transmitter's (drive.width x load.depth)."""
    values = {**TRANSDUCER, "transducer.mode": 2, "receive.width": scene["drive.width"]}
    if resistance is not None:
        values["receive.resistance"] = resistance
    return values


def transfer(p, f):
    """The receiver's H = V / v_f [V s/m] at f [Hz] for the parameters p
    (RX_PARAMS as read from the FMU): -(Z_s A / N) Z_e / (Z_e + Z_m'),
    Z_e = R_L || 1/(j w C0), Z_m' = R1 + Z_s A / N^2 + j w L1 + 1/(j w C1)
    (transducer::bvd::Receiver::transfer; docs/transducer.md)."""
    w = 2 * np.pi * np.asarray(f, dtype=float)
    n = p["bvd.forceFactor"]
    rrad = p["receive.radiationResistance"]
    za = rrad * n * n
    zm = p["bvd.R1"] + rrad + 1j * w * p["bvd.L1"] + 1 / (1j * w * p["bvd.C1"])
    ze = 1 / (1 / p["receive.resistance"] + 1j * w * p["bvd.C0"])
    return -(za / n) * ze / (ze + zm)


def run_pitch_catch(td, mp, rx, scene, stop_time=STOP_TIME, step=1e-8, volts=10.0,
                    rx_values=None, two_way=True, probe="probe", ring_down=RING_DOWN,
                    transducer_values=None, derivatives=True):
    """One pitch-catch run on three instantiated `Slave`s (the transmitter,
    MpsCrack, the receiver; reset afterwards). Returns the times, the
    record (couple.run_coupled's, with f"{probe}.u3/.v3/.h2/.h3" and
    "received", the receiver's bvd.voltage over the same times, and
    "received (gated)" over "t (gated)": the same continued for `ring_down`
    with the receiver's input gated off) and the receiver's RX_PARAMS.
    `transducer_values` replace the transmitter's TRANSDUCER; without
    `derivatives` no input derivatives are set (zero-order holds, as an SSP
    importer exchanges)."""
    rx.start(rx_values or receiver_values(scene))
    params = dict(zip(RX_PARAMS, rx.get(*RX_PARAMS)))
    f = rx.fmu
    v_in, v_out = rx.vr["receive.velocity"], rx.vr["bvd.voltage"]
    vname = f"{probe}.v3"
    n = int(round(stop_time / step))
    received = np.empty(n + 1)

    def exchange(k, t, rec):
        received[k] = f.getReal([v_out])[0]
        if k == n:
            return
        v = rec[vname][k]
        f.setReal([v_in], [v])
        if derivatives:
            dv = (v - rec[vname][k - 1]) / step if k > 0 else 0.0
            f.setRealInputDerivatives([v_in], [1], [dv])
        f.doStep(currentCommunicationPoint=t, communicationStepSize=step)

    outputs = (f"{probe}.u3", vname, f"{probe}.h2", f"{probe}.h3")
    t, rec = couple.run_coupled(td, mp, scene, stop_time, step, volts,
                                transducer_values=transducer_values or TRANSDUCER,
                                outputs=outputs, two_way=two_way, on_exchange=exchange,
                                derivatives=derivatives)
    m = int(round(ring_down / step))
    tail = np.empty(m)
    f.setReal([v_in], [0.0])
    f.setRealInputDerivatives([v_in], [1], [0.0])
    for j in range(m):
        f.doStep(currentCommunicationPoint=(n + j) * step, communicationStepSize=step)
        tail[j] = f.getReal([v_out])[0]
    rx.reset()
    rec["received"] = received
    rec["received (gated)"] = np.concatenate([received, tail])
    rec["t (gated)"] = np.arange(n + m + 1) * step
    return t, rec, params


def amplitude(t, x, f):
    """The amplitude [units of x] of the sinusoid at f with the same
    exact-bin Fourier sum over the record: 2 |sum x e^{-j 2 pi f t}| / N."""
    return 2 * abs(np.exp(-2j * np.pi * f * t) @ x) / len(t)


def analyse(t, rec, params, probe="probe", f0=F0):
    """The harmonic levels of one run: of the received voltage, of the
    probe velocity, MpsCrack's own (of u3, at the end of the run), the
    receiver's shaping 20 log10 |H(k f0)| / |H(f0)| and the predictions."""
    tg, vg = rec["t (gated)"], rec["received (gated)"]
    scale = len(tg) / len(t)
    out = {"V(f0)": amplitude(tg, vg, f0) * scale, "peak": np.max(np.abs(rec["received"]))}
    h1 = abs(transfer(params, f0))
    for k in (2, 3):
        shape = 20 * np.log10(abs(transfer(params, k * f0)) / h1)
        mps = rec[f"{probe}.h{k}"][-1]
        vel = level_db(t, rec[f"{probe}.v3"], k * f0, f0)
        out[k] = {
            # Over the record's length (the gated response's sums, scaled
            # to the record as the f0 amplitude is).
            "V": amplitude(tg, vg, k * f0) * scale,
            "received": level_db(tg, vg, k * f0, f0),
            "received (record)": level_db(t, rec["received"], k * f0, f0),
            "velocity": vel,
            "mpscrack": mps,
            "shape": shape,
            # u3 -> v3 multiplies the harmonic by k (j k w0 against j w0).
            "from mpscrack": mps + 20 * np.log10(k) + shape,
            "from velocity": vel + shape,
        }
    return out


def run_cases(transducer, mpscrack, stop_time=STOP_TIME, step=1e-8, volts=10.0,
              resistance=None, two_way=True, probe="probe", scene=None):
    """With and without the crack; returns the times and, by label, the
    record, the receiver's parameters and the analysis."""
    scene = dict(scene or SMALL_SCENE)
    td = Slave(transducer, "transmitter")
    mp = Slave(mpscrack, "mpscrack")
    rx = Slave(transducer, "receiver")
    cases = {}
    for label, crack in (("with crack", True), ("without crack", False)):
        t, rec, params = run_pitch_catch(td, mp, rx, {**scene, "crack.enabled": crack},
                                         stop_time, step, volts,
                                         receiver_values(scene, resistance), two_way, probe)
        cases[label] = (rec, params, analyse(t, rec, params, probe))
    for s in (td, mp, rx):
        s.close()
    return t, cases


def plot(out, t, cases, probe="probe", f0=F0):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for label, (rec, _, _) in cases.items():
        ax[0].plot(t * 1e6, rec[f"{probe}.v3"] * 1e3, lw=0.9, label=label)
        ax[1].plot(rec["t (gated)"] * 1e6, rec["received (gated)"] * 1e3, lw=0.9, label=label)
    for a in ax:
        a.axvline(t[-1] * 1e6, color="grey", lw=0.5, ls="--")
    ax[0].set_ylabel(f"{probe}.v3 [mm/s]")
    ax[1].set_ylabel("received bvd.voltage [mV]")
    ax[1].set_title("the velocity gated off at the dashed line, the receiver rings down", fontsize=9)
    ax[1].set_xlabel("time [us]")
    ax[0].legend()
    fig.tight_layout()
    fig.savefig(out / "pitch_catch_waveform.png", dpi=120)

    fig, ax = plt.subplots(figsize=(8, 4.5))
    freqs = np.linspace(0.05e6, 4e6, 800)
    for label, (rec, params, _) in cases.items():
        for key, style in (("received (gated)", "-"), (f"{probe}.v3", ":")):
            x = rec[key]
            tx = rec["t (gated)"] if key == "received (gated)" else t
            spec = np.abs(np.exp(-2j * np.pi * np.outer(freqs, tx)) @ x)
            ref = abs(np.exp(-2j * np.pi * f0 * tx) @ x)
            name = "received voltage" if key == "received (gated)" else key
            ax.plot(freqs / 1e6, 20 * np.log10(spec / ref + 1e-300), style, lw=0.9,
                    label=f"{name}, {label}")
    params = next(iter(cases.values()))[1]
    h = np.abs(transfer(params, freqs)) / abs(transfer(params, f0))
    ax.plot(freqs / 1e6, 20 * np.log10(h), color="grey", lw=1.2,
            label="receiver |H(f)| / |H(f0)|")
    for k in (2, 3):
        ax.axvline(k * f0 / 1e6, color="grey", lw=0.5, ls="--")
    ax.set_ylim(-100, 10)
    ax.set_xlabel("frequency [MHz]")
    ax.set_ylabel("dB re f0")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "pitch_catch_spectrum.png", dpi=120)


def report(cases, probe="probe"):
    lines = []
    for label, (_, params, a) in cases.items():
        lines.append(f"{label}: received peak {a['peak'] * 1e3:.1f} mV, at f0 {a['V(f0)'] * 1e3:.2f} mV "
                     f"(amplitudes 2 |X(f)| / N over the record's N samples)")
        for k in (2, 3):
            r = a[k]
            lines.append(
                f"  {k} f0: received {r['V'] * 1e6:.1f} uV, {r['received']:.2f} dB re f0 "
                f"(record alone {r['received (record)']:.2f} dB) | "
                f"MpsCrack {probe}.h{k} (u3) {r['mpscrack']:.2f} dB, + 20 log10 {k} + receiver "
                f"{r['shape']:+.2f} dB = {r['from mpscrack']:.2f} dB | {probe}.v3 {r['velocity']:.2f} dB "
                f"+ receiver = {r['from velocity']:.2f} dB")
    a, b = cases["with crack"][2], cases["without crack"][2]
    for k in (2, 3):
        lines.append(f"the crack lifts the received {k} f0 by {a[k]['received'] - b[k]['received']:.2f} dB "
                     f"(MpsCrack's {probe}.h{k} by {a[k]['mpscrack'] - b[k]['mpscrack']:.2f} dB)")
    return "\n".join(lines)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--transducer", default=str(FMU_DIR / "Transducer.fmu"))
    p.add_argument("--mpscrack", default=str(FMU_DIR / "MpsCrack.fmu"))
    p.add_argument("--out", required=True, type=Path)
    p.add_argument("--volts", type=float, default=10.0, help="burst amplitude [V]")
    p.add_argument("--step", type=float, default=1e-8, help="communication step [s]")
    p.add_argument("--stop-time", type=float, default=STOP_TIME)
    p.add_argument("--receive-resistance", type=float, default=None,
                   help="the receiver's load [Ohm] (default: the FMU's, 1 MOhm)")
    p.add_argument("--one-way", action="store_true",
                   help="do not feed drive.force back into the transmitter's load.force")
    a = p.parse_args(argv)
    a.out.mkdir(parents=True, exist_ok=True)
    t, cases = run_cases(a.transducer, a.mpscrack, a.stop_time, a.step, a.volts,
                         a.receive_resistance, not a.one_way)
    print(report(cases))
    with open(a.out / "pitch_catch.csv", "w", newline="") as f:
        w = csv.writer(f)
        # Over the coupled run's times (the ring-down is in the figures).
        w.writerow(["time", "voltage", *(f"{n} ({k})" for k in cases for n in ("probe.v3", "received"))])
        first = cases["with crack"][0]
        for k in range(len(t)):
            w.writerow([t[k], first["voltage"][k],
                        *(c[0][n][k] for c in cases.values() for n in ("probe.v3", "received"))])
    plot(a.out, t, cases)
    print(f"wrote {a.out / 'pitch_catch_waveform.png'}, {a.out / 'pitch_catch_spectrum.png'}, "
          f"{a.out / 'pitch_catch.csv'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
