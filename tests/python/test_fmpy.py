"""MpsCrack.fmu as fmpy users drive it.

The FMU is the one `cargo run --profile tool -p fmu -- build` writes
(target/fmu/MpsCrack.fmu, or the path in MPSCRACK_FMU).
"""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu

ROOT = Path(__file__).resolve().parents[2]
FMU = Path(os.environ.get("MPSCRACK_FMU", ROOT / "target" / "fmu" / "MpsCrack.fmu"))

# A coarse scene for the tests that check behaviour rather than physics.
COARSE = {"mesh.spacing": 1e-3}
# Direct drive: the FMU steps past a communication point before the next
# input is known, so the round-off checks below need a communication step of
# at least two internal steps: Courant 0.3 (dt = 34 ns at 1 mm) under the
# 0.1 us steps, with the same contact stiffness as the default.
DIRECT = {**COARSE, "drive.mode": 2, "solver.courant": 0.3, "crack.penalty": 0.1}


@pytest.fixture(scope="module")
def fmu_path():
    if not FMU.exists():
        pytest.fail(f"{FMU} is missing: run `cargo run --profile tool -p fmu -- build` first")
    return str(FMU)


def level_db(t, x, f, f0):
    """Level at exactly f relative to f0 of the unwindowed record [dB]."""
    def amp(freq):
        return abs(np.exp(-2j * np.pi * freq * t) @ x)
    return 20 * np.log10(amp(f) / amp(f0))


# The paper's method (its eq. 6 in double precision): the FMU's defaults
# are formulation 3 in single precision, whose 3rd harmonic at 0.25 mm is
# not resolved yet (docs/accuracy-speed.md).
PAPER_METHOD = {"solver.formulation": 1, "solver.singlePrecision": False}


def paper_probe2(fmu_path, start):
    """probe2.u3 of the paper's scene at l0 = 0.25 mm by the paper's method
    through simulate_fmu, to 40.5 us (one period before the bottom echo
    reaches the probe), with the start values `start`: (time, record)."""
    r = simulate_fmu(
        fmu_path,
        fmi_type="CoSimulation",
        stop_time=40.5e-6,
        output_interval=2e-8,
        start_values={"mesh.spacing": 0.25e-3, **PAPER_METHOD, **start},
        output=["probe2.u3"],
    )
    return r["time"], r["probe2.u3"]


def test_validate_fmu_finds_no_problems(fmu_path):
    assert validate_fmu(fmu_path) == []


def test_simulate_fmu_reproduces_the_harmonics(fmu_path):
    """Goal: the paper's claim through fmpy's simulate_fmu.

    Setup: the paper's scene at l0 = 0.25 mm, the second probe 10 mm below
    the crack, recorded to 40.5 us (one period before the bottom echo
    reaches it). Reference: the same run without the crack. Tolerance: the
    crack lifts the levels at exactly 2 and 3 MHz by more than 25 dB (the
    engine's own test measures about 50 and 36 dB).
    """
    levels = {}
    for crack in (True, False):
        t, x = paper_probe2(fmu_path, {"crack.enabled": crack})
        assert np.all(np.isfinite(x))
        levels[crack] = (level_db(t, x, 2e6, 1e6), level_db(t, x, 3e6, 1e6))
    print("levels with / without crack [dB]:", levels)
    assert levels[True][0] - levels[False][0] > 25
    assert levels[True][1] - levels[False][1] > 25


def test_single_precision_gives_the_double_precision_harmonics(fmu_path):
    """Goal: solver.singlePrecision through simulate_fmu changes the paper's
    harmonic levels by far less than anything a user reads.

    Setup: the scene of the test above with the crack, both precisions.
    Reference: double precision. Tolerance: the levels at 2 and 3 MHz within
    0.01 dB, every sample within 1e-4 of the peak (the engine's tests
    measure about 1e-6).
    """
    (t, d), (_, f) = (paper_probe2(fmu_path, {"solver.singlePrecision": s}) for s in (False, True))
    peak = np.max(np.abs(d))
    assert peak > 1e-10
    assert np.max(np.abs(f - d)) < 1e-4 * peak
    for h in (2e6, 3e6):
        a, b = level_db(t, d, h, 1e6), level_db(t, f, h, 1e6)
        print(f"{h / 1e6:.0f} MHz: {a:.4f} dB double, {b:.4f} dB single")
        assert abs(a - b) < 0.01


def test_direct_mode_follows_the_input_signal(fmu_path):
    """Goal: in direct mode the top face follows fmpy's input signal.

    Setup: a 1 MHz sine of 10 nm as the input table, communication every
    0.1 us; fmpy sets the input at each communication point and the FMU
    holds it over the step (fmpy 0.3.32's set_input_derivatives fails for a
    single input, so derivatives are tested with the master loop below).
    Reference: the input at the previous communication point. Tolerance:
    round-off (1e-12 of the amplitude).
    """
    ts = np.arange(0, 10e-6 + 1e-12, 0.05e-6)
    signal = np.array(
        list(zip(ts, 1e-8 * np.sin(2 * np.pi * 1e6 * ts))),
        dtype=[("time", np.float64), ("drive.amplitude", np.float64)],
    )
    r = simulate_fmu(
        fmu_path,
        fmi_type="CoSimulation",
        stop_time=10e-6,
        output_interval=0.1e-6,
        start_values=DIRECT,
        input=signal,
        output=["drive.u3", "probe.u3"],
    )
    held = np.interp(r["time"][:-1], ts, signal["drive.amplitude"])
    err = np.max(np.abs(r["drive.u3"][1:] - held))
    assert err < 1e-12 * 1e-8, err
    assert np.max(np.abs(r["drive.u3"])) > 0.9e-8


def test_direct_mode_interpolates_with_input_derivatives(fmu_path):
    """Goal: with fmi2SetRealInputDerivatives (order 1) the face follows
    u + u' (t - tc) inside each step.

    Setup: a master loop over 5 us, h = 0.1 us, the input a 1 MHz sine and
    its derivative set at each communication point. Reference: u(tc) + u'(tc)
    h at the end of each step. Tolerance: 1e-12 of the amplitude.
    """
    s, vrs = slave(fmu_path)
    s.instantiate()
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    for name in ("mesh.spacing", "solver.courant", "crack.penalty"):
        s.setReal([vrs[name]], [DIRECT[name]])
    s.setInteger([vrs["drive.mode"]], [2])
    s.exitInitializationMode()
    a, w = 1e-8, 2 * np.pi * 1e6
    t, h = 0.0, 0.1e-6
    worst = 0.0
    for k in range(50):
        s.setReal([vrs["drive.amplitude"]], [a * np.sin(w * t)])
        s.setRealInputDerivatives([vrs["drive.amplitude"]], [1], [a * w * np.cos(w * t)])
        s.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        expect = a * np.sin(w * t) + a * w * np.cos(w * t) * h
        t = (k + 1) * h
        worst = max(worst, abs(s.getReal([vrs["drive.u3"]])[0] - expect))
    s.terminate()
    s.freeInstance()
    assert worst < 1e-12 * a, worst


def slave(fmu_path, name="instance"):
    md = read_model_description(fmu_path)
    unzipped = extract(fmu_path)
    s = FMU2Slave(
        guid=md.guid,
        unzipDirectory=unzipped,
        modelIdentifier=md.coSimulation.modelIdentifier,
        instanceName=name,
    )
    vrs = {v.name: v.valueReference for v in md.modelVariables}
    return s, vrs


def test_fmu2slave_master_loop_matches_simulate_fmu(fmu_path):
    """Goal: a hand-written master loop gives what simulate_fmu gives.

    Setup: coarse scene, probe moved near the top so the wave reaches it,
    h = 0.1 us to 10 us. Reference: simulate_fmu with the same settings.
    Tolerance: 1e-12 of the peak (fmpy forms its communication times with
    its own rounding; an ulp of time moves the interpolated output by ~1e-14).
    """
    start = {**COARSE, "probe.x3": 0.09}
    ref = simulate_fmu(
        fmu_path,
        fmi_type="CoSimulation",
        stop_time=10e-6,
        output_interval=0.1e-6,
        start_values=start,
        output=["probe.u3"],
    )
    s, vrs = slave(fmu_path)
    s.instantiate()
    s.setupExperiment(startTime=0.0, stopTime=10e-6)
    s.enterInitializationMode()
    s.setReal([vrs["mesh.spacing"], vrs["probe.x3"]], [1e-3, 0.09])
    s.exitInitializationMode()
    out = [s.getReal([vrs["probe.u3"]])[0]]
    t, h = 0.0, 0.1e-6
    for k in range(100):
        s.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        t = (k + 1) * h
        out.append(s.getReal([vrs["probe.u3"]])[0])
    s.terminate()
    s.freeInstance()
    assert np.max(np.abs(ref["probe.u3"])) > 1e-9
    peak = np.max(np.abs(ref["probe.u3"]))
    assert np.max(np.abs(np.array(out) - ref["probe.u3"])) < 1e-12 * peak


RESTORE = """
import json, sys
sys.path.insert(0, {here!r})
from test_fmpy import slave
s, vrs = slave({fmu!r}, "restored")
s.instantiate()
state = s.deSerializeFMUstate(open({blob!r}, "rb").read())
s.setFMUstate(state)
s.freeFMUstate(state)
t, h, out = 5e-6, 0.1e-6, []
for k in range(50):
    s.doStep(currentCommunicationPoint=t, communicationStepSize=h)
    t = 5e-6 + (k + 1) * h
    out.append(s.getReal([vrs["probe.u3"]])[0])
print(json.dumps(out))
"""


def test_serialized_state_restores_in_another_process(fmu_path, tmp_path):
    """Goal: canSerializeFMUstate means a state saved here continues
    identically in another process. Reference: this process's own
    continuation. Tolerance: bit-identical.
    """
    s, vrs = slave(fmu_path)
    s.instantiate()
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.setReal([vrs["mesh.spacing"], vrs["probe.x3"]], [1e-3, 0.09])
    s.exitInitializationMode()
    t, h = 0.0, 0.1e-6
    for k in range(50):
        s.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        t = (k + 1) * h
    state = s.getFMUstate()
    blob = tmp_path / "state.bin"
    blob.write_bytes(bytes(s.serializeFMUstate(state)))
    s.freeFMUstate(state)
    out = []
    for k in range(50):
        s.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        t = 5e-6 + (k + 1) * h
        out.append(s.getReal([vrs["probe.u3"]])[0])
    s.terminate()
    s.freeInstance()
    code = RESTORE.format(here=str(Path(__file__).parent), fmu=fmu_path, blob=str(blob))
    other = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    restored = json.loads(other.stdout.strip().splitlines()[-1])
    assert max(abs(v) for v in out) > 1e-9
    assert restored == out


def test_a_corrupted_state_is_refused(fmu_path):
    s, vrs = slave(fmu_path)
    s.instantiate()
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.setReal([vrs["mesh.spacing"]], [1e-3])
    s.exitInitializationMode()
    state = s.getFMUstate()
    blob = bytearray(s.serializeFMUstate(state))
    s.freeFMUstate(state)
    blob[len(blob) // 2] ^= 0xFF
    with pytest.raises(Exception):
        s.deSerializeFMUstate(bytes(blob))
    # The instance is still usable after the refusal.
    s.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-7)
    s.terminate()
    s.freeInstance()


def test_bad_parameter_is_refused_with_its_name(fmu_path):
    messages = []

    def logger(component, instance, status, category, message):
        messages.append(message.decode())

    with pytest.raises(Exception):
        simulate_fmu(
            fmu_path,
            fmi_type="CoSimulation",
            stop_time=1e-6,
            start_values={"material.density": -5.0},
            logger=logger,
            debug_logging=True,
        )
    assert any("material.density" in m for m in messages), messages


def test_harmonic_and_velocity_outputs(fmu_path):
    """Goal: the probe velocities and running harmonic levels through
    simulate_fmu.

    Setup: the coarse scene (l0 = 1 mm) to 45 us with the communication
    step one internal step (solver.timeStep = 0.6 l0 / c_max), probe 2's
    gate [0, 40.5) us; probe2.u3, .v3, .h2, .h3 recorded. Reference: the
    levels at 2 and 3 MHz of the recorded probe2.u3 inside the gate (the
    unwindowed DTFT above, numpy's sum) and the difference quotient of u3.
    Tolerance: the final levels within 1e-6 dB; v3 at every point one step
    after the last within 1e-9 of its peak of (u3_k - u3_{k-1}) / dt (the
    velocity of the step that ends there); the levels -300 dB (the floor)
    at t = 0.
    """
    md = read_model_description(fmu_path)
    start = {v.name: float(v.start) for v in md.modelVariables if v.start is not None and v.type == "Real"}
    c_max = np.sqrt(start["material.C11"] / start["material.density"])
    dt = start["solver.courant"] * COARSE["mesh.spacing"] / c_max
    gate_end = 40.5e-6
    r = simulate_fmu(
        fmu_path,
        fmi_type="CoSimulation",
        stop_time=45e-6,
        output_interval=dt,
        # Double precision: the velocity check below is to round-off of
        # the state's own arithmetic (in single precision u and v are
        # rounded to f32 separately).
        start_values={**COARSE, "solver.singlePrecision": False,
                      "probe2.gateStart": 0.0, "probe2.gateEnd": gate_end},
        output=["probe2.u3", "probe2.v3", "probe2.h2", "probe2.h3"],
    )
    t, u, v = r["time"], r["probe2.u3"], r["probe2.v3"]
    assert r["probe2.h2"][0] == -300.0 and r["probe2.h3"][0] == -300.0
    inside = t < gate_end
    for name, f in (("probe2.h2", 2e6), ("probe2.h3", 3e6)):
        want = level_db(t[inside], u[inside], f, 1e6)
        got = r[name][-1]
        print(f"{name}: {got:.9f} dB, the record's {want:.9f} dB")
        assert abs(got - want) < 1e-6
    # The points one internal step apart (fmpy shortens the last step to
    # the stop time: there both are interpolated).
    full = np.abs(np.diff(t) - dt) < 1e-6 * dt
    assert np.count_nonzero(full) >= len(t) - 2
    peak = np.max(np.abs(v))
    assert peak > 0
    assert np.max(np.abs(v[1:] - np.diff(u) / dt)[full]) < 1e-9 * peak
