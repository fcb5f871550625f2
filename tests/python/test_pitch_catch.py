"""The pitch-catch chain through FMI (examples/python/pitch_catch.py):
voltage -> Transducer.fmu (transmit) -> MpsCrack.fmu -> Transducer.fmu
(receive) -> voltage; and the receiver on its own through fmpy.

The FMUs are the ones `cargo run --profile tool -p fmu -- build` writes
(target/fmu/, or the paths in TRANSDUCER_FMU and MPSCRACK_FMU).
"""

import numpy as np

import couple
import pitch_catch


def test_receiver_through_fmpy_is_its_transfer_function(fmus):
    """Goal: the receive mode of the packaged FMU is the transfer function
    pitch_catch.transfer, which the example uses to correct the levels.

    Setup: one Transducer.fmu instance in receive mode with the example's
    transducer (N = 6.8 C/m, R1 = 20 Ohm, aperture 20 mm x 19 mm) across
    50 Ohm and across the default 1 MOhm; receive.velocity = 1e-2 sin(w t)
    m/s with its derivative at every 2 ns step, at 1 and 2 MHz, 30 us; the
    phasor of bvd.voltage over the last 10 us (whole periods; the offset
    of the 1 MOhm load's slow mode and its drift fitted out). Reference:
    pitch_catch.transfer with the parameters read from the FMU (the
    formula transducer/tests/receive.rs checks the circuit against).
    Tolerance: 3e-4 relative (the first-order hold of the sine costs
    (w h)^2 / 6: 2.6e-5 at 1 MHz, 1.05e-4 at 2 MHz, as measured).
    """
    rx = couple.Slave(fmus[0], "receiver")
    for resistance in (50.0, None):
        for f in (1e6, 2e6):
            measured, params = sine_response(rx, pitch_catch.receiver_values(couple.SMALL_SCENE,
                                                                              resistance), f)
            want = pitch_catch.transfer(params, f)
            err = abs(measured - want) / abs(want)
            print(f"R_L = {params['receive.resistance']:.0e} Ohm, f = {f / 1e6:.0f} MHz: "
                  f"|H| = {abs(measured):.5e} V s/m (formula {abs(want):.5e}), rel. err {err:.2e}")
            assert err < 3e-4, (resistance, f, err)
    rx.close()


def sine_response(rx, values, f, amp=1e-2, h=2e-9, stop=30e-6, window=10e-6):
    """V / v_f measured on the receiver `rx` started with `values` for
    receive.velocity = amp sin(2 pi f t) (value and derivative each step):
    the least-squares phasor of bvd.voltage over the last `window`, with an
    offset and a drift. Returns it and the receiver's RX_PARAMS."""
    rx.start(values)
    params = dict(zip(pitch_catch.RX_PARAMS, rx.get(*pitch_catch.RX_PARAMS)))
    f_in, f_out = rx.vr["receive.velocity"], rx.vr["bvd.voltage"]
    w = 2 * np.pi * f
    n = int(round(stop / h))
    t = np.arange(n + 1) * h
    v = np.empty(n + 1)
    v[0] = rx.fmu.getReal([f_out])[0]
    for k in range(n):
        rx.fmu.setReal([f_in], [amp * np.sin(w * t[k])])
        rx.fmu.setRealInputDerivatives([f_in], [1], [amp * w * np.cos(w * t[k])])
        rx.fmu.doStep(currentCommunicationPoint=t[k], communicationStepSize=h)
        v[k + 1] = rx.fmu.getReal([f_out])[0]
    rx.reset()
    sel = t >= stop - window
    ts = t[sel]
    basis = np.column_stack([np.cos(w * ts), np.sin(w * ts), np.ones_like(ts), ts - ts[0]])
    ca, sa = np.linalg.lstsq(basis, v[sel], rcond=None)[0][:2]
    # a cos + b sin is the phasor a - j b; the input amp sin is -j amp.
    return (ca - 1j * sa) / (-1j * amp), params


def test_pitch_catch_receives_the_cracks_harmonics(fmus, tmp_path):
    """Goal: the crack's harmonics arrive in the received voltage, shaped
    by the receiver's band-pass as its transfer function says, and the
    example writes its figures.

    Setup: pitch_catch.run_cases: the 5-cycle 10 V, 1 MHz burst into the
    transmitter (two-way), MpsCrack's small scene, probe A's free-surface
    velocity probe.v3 into the receiver (1 MOhm), 10 ns steps to 28 us,
    then the receiver alone for 20 us with its input gated off (it rings
    down to e^-12), with and without the crack; the levels at exactly
    k f0 re f0 of the whole records. Reference: the run without the crack;
    the levels of probe.v3 (its record to 28 us) corrected by the
    receiver's 20 log10 |H(k f0)| / |H(f0)| (-16.9 dB at 2 f0, -26.0 dB at
    3 f0); MpsCrack's own probe.h2/h3 (of u3, whole run) + 20 log10 k (u3
    to v3) + the same correction. Tolerances: the crack lifts the received
    2 f0 and 3 f0 by more than 20 dB (measured 41.3 and 31.8 dB); the
    received levels within 0.25 dB of the corrected probe.v3 levels
    (measured at most 0.07 dB: what is left is the receiver's first-order
    hold of its input) and within 2 dB of the corrected probe.h2/h3
    (measured 0.08 to 1.42 dB: probe.h2/h3 sum u3 at the internal steps,
    and u3 is not back at rest at 28 us, so its levels and v3's are not
    exactly k apart).
    """
    t, cases = pitch_catch.run_cases(*fmus)
    print(pitch_catch.report(cases))
    for label, (rec, _, a) in cases.items():
        assert np.all(np.isfinite(rec["received"])), label
        assert a["peak"] > 1e-3, (label, a["peak"])
    a, b = cases["with crack"][2], cases["without crack"][2]
    for k in (2, 3):
        assert a[k]["received"] - b[k]["received"] > 20, k
        for label, (_, _, r) in cases.items():
            assert abs(r[k]["received"] - r[k]["from velocity"]) < 0.25, (label, k, r[k])
            assert abs(r[k]["received"] - r[k]["from mpscrack"]) < 2.0, (label, k, r[k])
    pitch_catch.plot(tmp_path, t, cases)
    for f in ("pitch_catch_waveform.png", "pitch_catch_spectrum.png"):
        assert (tmp_path / f).stat().st_size > 1000, f
