"""The pitch-catch system as an SSP file, run by two SSP importers (fmpy's
SSP support and libcosim through libcosimpy), against the Python master of
pitch_catch.py.

examples/ssp/pitch_catch/ holds the system: SystemStructure.ssd (the
transmitter, MpsCrack as "plate" and the receiver, their connections),
each component's parameters bound from its .ssv (transmitter.ssv,
plate.ssv, receiver.ssv), and Intact.ssd, the same with plate_intact.ssv,
without the crack. This script packs them with the FMUs of target/fmu into
a directory (for libcosim, which reads an .ssd) and PitchCatch.ssp (for
fmpy, which reads the zip). fmpy's simulate_ssp does not apply the
parameter bindings of the .ssd (it takes one parameter set, names prefixed
by the component): the script hands it the components' sets as fmpy's
read_ssd parsed them, prefixed.

What the interface does for the importers: neither sets input derivatives,
so every exchange is a zero-order hold; neither has a signal source, so
the transmitter makes its own burst (source.burstAmplitude and friends);
fmpy's SSP copies connections without their linear transformations, so
the transmitter offers its displacement with MpsCrack's sign, face.u3 =
-face.x, and no connection needs one. fmpy's SSP reads an .ssv Boolean as
the string it is and sets "false" as true (its set_value compares the
string with 0.0), so through fmpy the system runs only with the crack (the
default); libcosim runs both.

    python examples/python/pitch_catch_ssp.py --out out/pitch_catch_ssp
"""

import argparse
import shutil
import sys
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import pitch_catch  # noqa: E402
from couple import FMU_DIR, level_db  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
SSP_DIR = ROOT / "examples" / "ssp" / "pitch_catch"
NS = {"ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues"}
# What the runs record: (component, variable).
SIGNALS = (("receiver", "bvd.voltage"), ("plate", "probe.v3"), ("plate", "probe.h2"),
           ("plate", "probe.h3"), ("transmitter", "face.x"))


def parameters(ssv):
    """{variable: value} of an .ssv file (values as Python numbers and
    booleans)."""
    out = {}
    for p in ET.parse(ssv).getroot().iterfind("ssv:Parameters/ssv:Parameter", NS):
        (value,) = list(p)
        kind, text = value.tag.split("}")[1], value.get("value")
        out[p.get("name")] = {"Real": float, "Integer": int,
                              "Boolean": lambda s: s == "true"}[kind](text)
    return out


def system_parameters(crack=True):
    """{component: {variable: value}} of the system's bindings."""
    return {"transmitter": parameters(SSP_DIR / "transmitter.ssv"),
            "plate": parameters(SSP_DIR / ("plate.ssv" if crack else "plate_intact.ssv")),
            "receiver": parameters(SSP_DIR / "receiver.ssv")}


def assemble(out, transducer, mpscrack):
    """The SSP directory (out/system) and the zipped PitchCatch.ssp."""
    system = out / "system"
    (system / "resources").mkdir(parents=True, exist_ok=True)
    for f in SSP_DIR.iterdir():
        shutil.copy(f, system / f.name)
    shutil.copy(transducer, system / "resources" / "Transducer.fmu")
    shutil.copy(mpscrack, system / "resources" / "MpsCrack.fmu")
    ssp = out / "PitchCatch.ssp"
    with zipfile.ZipFile(ssp, "w", zipfile.ZIP_DEFLATED) as z:
        for f in sorted(system.rglob("*")):
            if f.is_file():
                z.write(f, f.relative_to(system).as_posix())
    return system, ssp


def run_fmpy(ssp, stop_time, step):
    """fmpy's simulate_ssp with the components' parameter bindings as one
    set. Its rows hold, at each time t, the outputs after the step from t:
    shifted here to t + h, with the rest state at 0 in front."""
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import ParameterSet, find_components, read_ssd

    merged = ParameterSet(name="PitchCatch")
    for component in find_components(read_ssd(str(ssp)).system):
        for binding in component.parameterBindings:
            for parameter_set in binding.parameterValues:
                for p in parameter_set.parameters:
                    p.name = f"{component.name}.{p.name}"
                    merged.parameters.append(p)
    rows = simulate_ssp(str(ssp), stop_time=stop_time - step / 2, step_size=step,
                        parameter_set=merged)
    t = np.concatenate([[0.0], rows["time"] + step])
    rec = {f"{c}.{v}": np.concatenate([[0.0], rows[f"{c}.{v}"]]) for c, v in SIGNALS}
    # The harmonic levels before the first step: the floor.
    for k in ("plate.probe.h2", "plate.probe.h3"):
        rec[k][0] = -300.0
    return t, rec


def run_libcosim(ssd, stop_time, step):
    """libcosim's SSP loader on `ssd` (fixed step), one step per call, a
    last-value observer read at every communication point."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimObserver import CosimObserver

    step_ns = int(round(step * 1e9))
    execution = CosimExecution.from_ssp_file(str(ssd), step_size=step_ns)
    observer = CosimObserver.create_last_value()
    assert execution.add_observer(observer=observer)
    index = {s.name.decode(): s.index for s in execution.slave_infos()}
    refs = {}
    for c, v in SIGNALS:
        (ref,) = [x.reference for x in execution.slave_variables(index[c]) if x.name.decode() == v]
        refs[f"{c}.{v}"] = (index[c], ref)
    n = int(round(stop_time / step))
    rec = {k: np.empty(n + 1) for k in refs}
    for k in range(n + 1):
        if k > 0:
            assert execution.step(1), f"libcosim step {k} failed"
        for name, (i, r) in refs.items():
            rec[name][k] = observer.last_real_values(i, [r])[0]
    return np.arange(n + 1) * step, rec


def run_master(transducer, mpscrack, stop_time, step, crack, derivatives=True):
    """pitch_catch.py's master on the SSP's parameters: with `derivatives`
    as the example runs (the burst from the master, input derivatives at
    every exchange); without, as the importers run it (the transmitter's
    internal burst, zero-order holds)."""
    p = system_parameters(crack)
    scene = {k: v for k, v in p["plate"].items() if k != "drive.mode"}
    tx = p["transmitter"]
    td = pitch_catch.Slave(transducer, "transmitter")
    mp = pitch_catch.Slave(mpscrack, "plate")
    rx = pitch_catch.Slave(transducer, "receiver")
    if derivatives:
        volts = tx["source.burstAmplitude"]
        tx = {k: v for k, v in tx.items() if not k.startswith("source.burst")}
    else:
        volts = 0.0
    t, rec, _ = pitch_catch.run_pitch_catch(td, mp, rx, scene, stop_time, step, volts,
                                            rx_values=p["receiver"], transducer_values=tx,
                                            derivatives=derivatives)
    for s in (td, mp, rx):
        s.close()
    return t, {"receiver.bvd.voltage": rec["received"], "plate.probe.v3": rec["probe.v3"],
               "plate.probe.h2": rec["probe.h2"], "plate.probe.h3": rec["probe.h3"],
               "transmitter.face.x": rec["face.x"]}


def summary(t, rec, f0=1e6):
    v = rec["receiver.bvd.voltage"]
    return {"peak": float(np.max(np.abs(v))),
            "h2": level_db(t, v, 2 * f0, f0), "h3": level_db(t, v, 3 * f0, f0),
            "probe.h2": float(rec["plate.probe.h2"][-1]), "probe.h3": float(rec["plate.probe.h3"][-1])}


def compare(ref, other):
    """The largest difference of the received voltage relative to its
    peak, and the level differences [dB]."""
    (t0, a), (t1, b) = ref, other
    assert len(t0) == len(t1) and np.allclose(t0, t1, rtol=0, atol=1e-15), (len(t0), len(t1))
    va, vb = a["receiver.bvd.voltage"], b["receiver.bvd.voltage"]
    sa, sb = summary(t0, a), summary(t1, b)
    return {"voltage": float(np.max(np.abs(va - vb)) / np.max(np.abs(va))),
            **{k: sb[k] - sa[k] for k in ("h2", "h3", "probe.h2", "probe.h3")}}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--transducer", default=str(FMU_DIR / "Transducer.fmu"))
    p.add_argument("--mpscrack", default=str(FMU_DIR / "MpsCrack.fmu"))
    p.add_argument("--out", required=True, type=Path)
    p.add_argument("--step", type=float, default=1e-8)
    p.add_argument("--stop-time", type=float, default=pitch_catch.STOP_TIME)
    a = p.parse_args(argv)
    a.out.mkdir(parents=True, exist_ok=True)
    system, ssp = assemble(a.out, a.transducer, a.mpscrack)
    runs = run_all(system, ssp, a.transducer, a.mpscrack, a.stop_time, a.step)
    print(report(runs))
    return 0


def run_all(system, ssp, transducer, mpscrack, stop_time=pitch_catch.STOP_TIME, step=1e-8):
    """{(case, runner): (t, rec)}: the example's master, the master as the
    importers exchange, libcosim, and fmpy (with the crack only)."""
    runs = {}
    for crack in (True, False):
        label = "with crack" if crack else "without crack"
        runs[(label, "master")] = run_master(transducer, mpscrack, stop_time, step, crack)
        runs[(label, "master, zero-order hold")] = run_master(transducer, mpscrack, stop_time,
                                                              step, crack, derivatives=False)
        ssd = system / ("SystemStructure.ssd" if crack else "Intact.ssd")
        runs[(label, "libcosim")] = run_libcosim(ssd, stop_time, step)
        if crack:
            runs[(label, "fmpy")] = run_fmpy(ssp, stop_time, step)
    return runs


def report(runs):
    lines = []
    for (label, runner), run in runs.items():
        s = summary(*run)
        line = (f"{label}, {runner}: received peak {s['peak'] * 1e3:.4f} mV, 2 f0 {s['h2']:.3f} dB, "
                f"3 f0 {s['h3']:.3f} dB (the 28 us record); probe.h2 {s['probe.h2']:.3f} dB, "
                f"probe.h3 {s['probe.h3']:.3f} dB")
        for ref in ("master, zero-order hold", "master"):
            if runner not in ("master", ref):
                d = compare(runs[(label, ref)], run)
                line += (f"\n    against the {ref}: voltage within {d['voltage']:.2e} of its peak, "
                         f"2 f0 {d['h2']:+.3f} dB, 3 f0 {d['h3']:+.3f} dB, probe.h2 {d['probe.h2']:+.3f} dB, "
                         f"probe.h3 {d['probe.h3']:+.3f} dB")
        lines.append(line)
    return "\n".join(lines)


if __name__ == "__main__":
    sys.exit(main())
