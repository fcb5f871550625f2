"""MpsCrack.fmu run by importers other than fmpy, installed from PyPI by the
test command.

libcosim (libcosimpy) reads every variable of the FMU after
fmi2EnterInitializationMode and raises on any status but fmi2OK; it aborted
the host process before the calculated parameters became readable there.
OMSimulator's Python package downloads its binaries from outside the
package registry when it installs, so it cannot run here: its call sequence
is replayed at the C level by tests/importer_patterns.rs (README,
"Importers").
"""

import os
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
FMU = Path(os.environ.get("MPSCRACK_FMU", ROOT / "target" / "fmu" / "MpsCrack.fmu"))

from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimObserver import CosimObserver
from libcosimpy.CosimSlave import CosimLocalSlave


def variables(execution, index):
    """name -> (value reference, type, causality) of the slave's variables."""
    out = {}
    for v in execution.slave_variables(index):
        out[v.name.decode()] = (v.reference, v.type, v.causality)
    return out


def test_libcosim_runs_the_fmu_at_a_small_scene():
    """Goal: libcosim instantiates, initializes (reading every variable in
    Initialization Mode) and steps the FMU.
    Setup: l0 = 1 mm, probe A at x3 = 90 mm (10 mm below the driven face),
    communication step 20 ns, 8 us of simulated time (400 steps), a
    last-value observer.
    Reference: every libcosim call succeeds; after the run probe.u3 is finite
    and the wave has reached probe A (|u3| above 1e-3 of the 10 nm drive at
    some sample); solver.stabilityLimit is finite and above solver.timeStep;
    the probe velocities and harmonic levels finite, probe A's above the
    -300 dB floor.
    """
    if not FMU.exists():
        pytest.fail(f"{FMU} is missing: run `cargo run --profile tool -p fmu -- build` first")
    step_ns = 20
    execution = CosimExecution.from_step_size(step_size=step_ns)
    slave = CosimLocalSlave(fmu_path=str(FMU), instance_name="mps")
    index = execution.add_local_slave(local_slave=slave)
    assert index == 0
    names = variables(execution, index)
    for key in ["mesh.spacing", "probe.x3", "probe.u3", "solver.stabilityLimit",
                "solver.timeStep", "mesh.particles"]:
        assert key in names, sorted(names)
    assert execution.real_initial_value(index, names["mesh.spacing"][0], 1e-3)
    assert execution.real_initial_value(index, names["probe.x3"][0], 0.09)
    observer = CosimObserver.create_last_value()
    assert execution.add_observer(observer=observer)

    probe = names["probe.u3"][0]
    peak = 0.0
    for _ in range(8):
        # 50 steps of 20 ns: 1 us per call
        assert execution.step(50), "libcosim step failed"
        u3 = observer.last_real_values(index, [probe])[0]
        assert np.isfinite(u3)
        peak = max(peak, abs(u3))
    assert execution.status().current_time == 8000
    assert peak > 1e-3 * 1e-8, peak

    dt, limit = observer.last_real_values(
        index, [names["solver.timeStep"][0], names["solver.stabilityLimit"][0]])
    assert np.isfinite(limit) and limit > dt > 0, (dt, limit)
    particles = observer.last_integer_values(index, [names["mesh.particles"][0]])[0]
    # The defaults' formulation 3 adds a twin for each particle of the
    # crack's row along the 2 mm crack (its upper face): 2 mm / 1 mm + 1.
    assert particles == 51 * 101 + 3
    # The probe velocities and harmonic levels reach its observer: finite,
    # and probe A (gated over the whole run) has heard the wave, above the
    # -300 dB floor.
    new = ["probe.v3", "probe.h2", "probe.h3", "probe2.v3", "probe2.h2", "probe2.h3"]
    values = observer.last_real_values(index, [names[n][0] for n in new])
    assert np.all(np.isfinite(values)), values
    assert -300 < values[1] < 0 and -300 < values[2] < 0, values
