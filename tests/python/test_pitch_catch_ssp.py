"""The pitch-catch system as an SSP file (examples/ssp/pitch_catch/) run by
fmpy's SSP support and by libcosim (examples/python/pitch_catch_ssp.py),
against the Python master of pitch_catch.py.

The FMUs are the ones `cargo run --profile tool -p fmu -- build` writes
(target/fmu/, or the paths in TRANSDUCER_FMU and MPSCRACK_FMU).
"""

import couple
import pitch_catch
import pitch_catch_ssp as ssp


def test_the_parameter_sets_are_the_examples():
    """Goal: the SSP's parameter sets are the pitch-catch example's: the
    small scene in direct drive, the coupled transducer at both ends (the
    receiver in receive mode with the transmitter's aperture), the
    transmitter's internal burst the master's 5-cycle 10 V burst at 1 MHz;
    plate_intact.ssv the same without the crack."""
    p = ssp.system_parameters()
    assert p["plate"] == {**couple.SMALL_SCENE, "drive.mode": 2}
    assert p["transmitter"] == {**pitch_catch.TRANSDUCER, "source.burstAmplitude": 10.0,
                                "source.burstFrequency": pitch_catch.F0, "source.burstCycles": 5.0}
    assert p["receiver"] == pitch_catch.receiver_values(couple.SMALL_SCENE)
    q = ssp.system_parameters(crack=False)
    assert q == {**p, "plate": {**p["plate"], "crack.enabled": False}}


def test_two_ssp_importers_run_the_pitch_catch_system(fmus, tmp_path):
    """Goal: the SSP file runs in fmpy's SSP support and in libcosim and
    gives the Python master's result.

    Setup: pitch_catch_ssp.run_all: the system packed with the FMUs, 10 ns
    steps to 28 us; libcosim with and without the crack (SystemStructure.ssd,
    Intact.ssd), fmpy with the crack (its SSP sets an .ssv Boolean "false"
    as true); the master of pitch_catch.py as the importers exchange (no
    input derivatives, the transmitter's internal burst) and as the example
    runs (input derivatives, the master's burst). Reference: the masters.
    Tolerances: against the zero-order-hold master, the received voltage
    within 1e-9 of its peak at every point (measured 3.2e-12 libcosim,
    1.6e-13 fmpy: the same exchanges, the burst's time from the importers'
    clocks); against the example's master, within 0.15 of the peak
    (measured 9.4e-2: each zero-order hold lags half a step) and, with the
    crack, the received level at 2 f0 and MpsCrack's probe.h2/h3 within
    0.5 dB (measured -0.10, -0.05, -0.10 dB); the crack lifts libcosim's
    received 2 f0 by more than 15 dB (measured 22.5 dB over the 28 us
    record, whose end still rings: the gated levels of pitch_catch.py are
    the example's).
    """
    system, archive = ssp.assemble(tmp_path, *fmus)
    runs = ssp.run_all(system, archive, *fmus)
    print(ssp.report(runs))
    for (label, runner), run in runs.items():
        if runner in ("libcosim", "fmpy"):
            d = ssp.compare(runs[(label, "master, zero-order hold")], run)
            assert d["voltage"] < 1e-9, (label, runner, d)
            d = ssp.compare(runs[(label, "master")], run)
            assert d["voltage"] < 0.15, (label, runner, d)
            if label == "with crack":
                for k in ("h2", "probe.h2", "probe.h3"):
                    assert abs(d[k]) < 0.5, (label, runner, k, d)
    lift = (ssp.summary(*runs[("with crack", "libcosim")])["h2"]
            - ssp.summary(*runs[("without crack", "libcosim")])["h2"])
    assert lift > 15, lift
