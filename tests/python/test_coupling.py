"""Transducer.fmu into MpsCrack.fmu (direct drive) through the example
master examples/python/couple.py, and Transducer.fmu on its own.

The FMUs are the ones `cargo run --profile tool -p fmu -- build` writes
(target/fmu/, or the paths in TRANSDUCER_FMU and MPSCRACK_FMU).
"""

import numpy as np
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu

import couple


def test_transducer_validates(fmus):
    assert validate_fmu(fmus[0]) == []


def test_transducer_resonance_through_simulate_fmu(fmus):
    """The calculated parameters through fmpy: f_s = 1 MHz and f_p =
    f_s sqrt(1 + C1/C0) for the defaults and for changed C0."""
    r = simulate_fmu(fmus[0], fmi_type="CoSimulation", stop_time=1e-7,
                     start_values={"bvd.C0": 1e-9},
                     output=["bvd.seriesResonance", "bvd.parallelResonance"])
    fs, fp = r["bvd.seriesResonance"][-1], r["bvd.parallelResonance"][-1]
    assert abs(fs / 1e6 - 1) < 1e-5
    assert abs(fp / (fs * np.sqrt(1 + 0.5e-9 / 1e-9)) - 1) < 1e-12


def test_coupled_run_shows_the_harmonics(fmus):
    """Goal: the crack's harmonics survive the transducer in the loop.

    Setup: couple.py's master, a 5-cycle 10 V burst at 1 MHz into the
    default transducer, its face displacement into MpsCrack's direct drive
    with the face velocity as input derivative, every 10 ns; the small
    scene (l0 = 0.25 mm, 20 x 30 mm, probe 2 5 mm below the crack) to
    16 us, with and without the crack. Reference: the run without the
    crack. Tolerance: the crack lifts the levels at exactly 2 f0 and 3 f0
    (re f0) of probe2.u3 by more than 10 dB (measured 16 and 24 dB).
    Also: the top face follows -face.x; with the derivative the drive's
    linear extrapolation misses by (w h)^2 / 2 = 2e-3 of the peak, without
    it by w h = 6e-2: 1e-2 tells them apart.
    """
    td = couple.Slave(fmus[0], "transducer")
    mp = couple.Slave(fmus[1], "mpscrack")
    levels, peaks = {}, {}
    for crack in (True, False):
        t, rec = couple.run_coupled(td, mp, {**couple.SMALL_SCENE, "crack.enabled": crack},
                                    couple.SMALL_STOP_TIME, outputs=("probe2.u3", "drive.u3"))
        x = rec["probe2.u3"]
        assert np.all(np.isfinite(x)) and np.max(np.abs(x)) > 1e-9
        levels[crack] = couple.harmonics(t, x)
        peak = np.max(np.abs(rec["face.x"]))
        peaks[crack] = peak
        miss = np.max(np.abs(rec["drive.u3"][1:] + rec["face.x"][1:]))
        assert miss < 1e-2 * peak, (miss, peak)
    td.close()
    mp.close()
    print("2f0, 3f0 re f0 with / without crack [dB]:", levels)
    assert 5e-9 < peaks[True] < 20e-9, peaks
    assert levels[True][0] - levels[False][0] > 10
    assert levels[True][1] - levels[False][1] > 10


def test_two_way_coupling_balances_energy_and_converges(fmus):
    """Goal: with the plate's reaction fed back (MpsCrack drive.force into
    Transducer load.force), the coupled pair conserves energy and converges
    with the communication step.

    Setup: couple.py's master with two_way, the small scene without the
    crack, 16 us (the 5-cycle burst and the loaded ring-down), at
    communication steps h = 20, 10 and 5 ns. Energy: the source's work
    int V_s i dt against the circuit's losses int (R_s i^2 + R1 i_m^2) dt
    plus the work on the plate, load.depth x int F face.v dt (trapezoids
    over the communication points; what is left stored at 16 us is
    negligible). Reference: the balance, and the input energy's
    differences between the steps. Tolerance: the balance within 2e-2 of
    the input at every h (measured 5.4e-3, 2.9e-4, -4.3e-4: the
    trapezoids and the coupling's lag are first-order-small pieces of it);
    the plate takes between 5 and 50 % of the input (measured 17 %); the
    input energy converges with an observed order between 1.5 and 2.5
    (measured 1.8: the inputs' derivatives make the exchange second order
    in h).
    """
    td = couple.Slave(fmus[0], "transducer")
    mp = couple.Slave(fmus[1], "mpscrack")
    rs, r1, depth = None, None, None
    energy = {}
    for h in (2e-8, 1e-8, 5e-9):
        t, rec = couple.run_coupled(td, mp, {**couple.SMALL_SCENE, "crack.enabled": False},
                                    couple.SMALL_STOP_TIME, step=h, outputs=(), two_way=True)
        if rs is None:
            td.start({})
            rs, r1, depth = td.get("source.resistance", "bvd.R1", "load.depth")
            td.reset()
        i, im = rec["source.current"], rec["bvd.motionalCurrent"]
        e_in = np.trapezoid(rec["voltage"] * i, t)
        e_loss = np.trapezoid(rs * i * i + r1 * im * im, t)
        e_plate = depth * np.trapezoid(rec["drive.force"] * rec["face.v"], t)
        miss = (e_in - e_loss - e_plate) / e_in
        print(f"h {h:.0e}: in {e_in:.4e} J, losses {e_loss:.4e} J, plate {e_plate:.4e} J, "
              f"balance {miss:+.2e}")
        assert abs(miss) < 2e-2, (h, miss)
        assert 0.05 < e_plate / e_in < 0.5, (h, e_plate / e_in)
        energy[h] = e_in
    td.close()
    mp.close()
    order = np.log2(abs(energy[2e-8] - energy[1e-8]) / abs(energy[1e-8] - energy[5e-9]))
    print(f"observed order of the input energy: {order:.2f}")
    assert 1.5 < order < 2.5, order


def test_example_writes_its_figures(fmus, tmp_path):
    assert couple.main(["--transducer", fmus[0], "--mpscrack", fmus[1], "--out", str(tmp_path),
                        "--stop-time", "8e-6"]) == 0
    for f in ("waveform.png", "spectrum.png", "couple.csv"):
        assert (tmp_path / f).stat().st_size > 1000, f
