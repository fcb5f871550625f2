//! The probe velocities and harmonic levels through the FMU's C API (the
//! small scene of the FMU tests: l0 = 1 mm, the crack, probe A 10 mm below
//! the driven face, probe 2 at its default 10 mm below the crack, reached
//! after about 24 us): readable in Initialization Mode, equal to the
//! analysis of the recorded probes, independent of the communication
//! grid, restored bit for bit, the gates checked.

mod fmu_common;

use fmu_common::*;
use mpscrack::engine::analysis::{harmonics, Gate, LEVEL_FLOOR_DB};

/// The new outputs: velocities, then levels.
const V: [u32; 4] = [vr::PROBE_V1, vr::PROBE_V3, vr::PROBE2_V1, vr::PROBE2_V3];
const H: [u32; 4] = [vr::PROBE_H2, vr::PROBE_H3, vr::PROBE2_H2, vr::PROBE2_H3];

/// Probe A's gate in these tests [s]: from the wave's arrival (about 3 us)
/// to before its echoes.
const GATE_A: (f64, f64) = (2e-6, 2e-5);

fn setup() -> Setup {
    Setup::small(6e-5)
        .real(vr::PROBE_GATE_START, GATE_A.0)
        .real(vr::PROBE_GATE_END, GATE_A.1)
}

fn reals(inst: &Inst, vrs: &[u32]) -> Vec<f64> {
    let (s, v) = inst.get_reals(vrs);
    assert_eq!(s, fmi2OK, "{:?}", inst.records());
    v
}

/// Goal: importers that read every variable in Initialization Mode
/// (libcosim) read the new outputs there.
/// Setup: instantiate, setupExperiment, enterInit; read the eight.
/// Reference: fmi2OK; velocities 0, levels at the floor (-300 dB: finite,
/// no sample yet).
#[test]
fn the_new_outputs_read_in_initialization_mode() {
    let inst = instantiate("init reads");
    assert_eq!(inst.setup_experiment(0.0, Some(1e-6)), fmi2OK);
    assert_eq!(inst.enter_init(), fmi2OK);
    assert_eq!(reals(&inst, &V), [0.0; 4]);
    assert_eq!(reals(&inst, &H), [LEVEL_FLOOR_DB; 4]);
}

/// Goal: the harmonic outputs at the end of a run are the analysis of the
/// recorded probes, whatever the communication grid.
/// Setup: the small scene with probe A gated to [2, 20) us and probe 2 at
/// its default gate ([0, 40.503) us): (a) communication steps of exactly
/// one internal step (solver.timeStep) to 45 us, probe.u3 and probe2.u3
/// recorded at every point from t = 0; (b) a second instance with
/// communication steps of 7.3 internal steps to the last point before
/// 45 us.
/// Reference: `engine::analysis::harmonics` of record (a) with the gates
/// (sample interval dt, t0 = 0), for (b) of its samples up to (b)'s end:
/// within 1e-9 dB (the record's values at the points are the internal
/// steps' to the last bit or two: the importer's time is a sum of steps);
/// the levels finite and above the floor.
#[test]
fn the_levels_are_the_analysis_of_the_recorded_probes() {
    let fine = instantiate("every step");
    fine.init(&setup());
    let dt = fine.real(vr::SOLVER_TIME_STEP);
    let f0 = fine.real(vr::DRIVE_FREQUENCY);
    let gate_b = Gate {
        start: fine.real(vr::PROBE2_GATE_START),
        end: fine.real(vr::PROBE2_GATE_END),
    };
    let gate_a = Gate {
        start: GATE_A.0,
        end: GATE_A.1,
    };
    let n = (45e-6 / dt) as usize;
    let u = |inst: &Inst| reals(inst, &[vr::PROBE_U3, vr::PROBE2_U3]);
    let (mut a, mut b) = (Vec::new(), Vec::new());
    let mut push = |x: Vec<f64>| {
        a.push(x[0]);
        b.push(x[1]);
    };
    push(u(&fine));
    let mut t = 0.0;
    for _ in 0..n {
        assert_eq!(fine.step(t, dt), fmi2OK, "{:?}", fine.records());
        t += dt;
        push(u(&fine));
    }
    let levels = |a: &[f64], b: &[f64]| {
        let (ha, hb) = (
            harmonics(a, 0.0, dt, f0, gate_a),
            harmonics(b, 0.0, dt, f0, gate_b),
        );
        [ha.h2_db, ha.h3_db, hb.h2_db, hb.h3_db]
    };
    let want = levels(&a, &b);
    let got = reals(&fine, &H);
    for j in 0..4 {
        assert!(
            (got[j] - want[j]).abs() < 1e-9,
            "every step, level {j}: {} against {}",
            got[j],
            want[j]
        );
        assert!(got[j] > -200.0 && got[j] < 0.0, "{got:?}");
    }
    let coarse = instantiate("7.3 steps");
    coarse.init(&setup());
    let h = 7.3 * dt;
    let m = (45e-6 / h) as usize;
    let mut t = 0.0;
    for _ in 0..m {
        assert_eq!(coarse.step(t, h), fmi2OK, "{:?}", coarse.records());
        t += h;
    }
    let reached = (t / dt + 1e-6).floor() as usize;
    let want = levels(&a[..=reached], &b[..=reached]);
    let got = reals(&coarse, &H);
    for j in 0..4 {
        assert!(
            (got[j] - want[j]).abs() < 1e-9,
            "7.3 steps, level {j}: {} against {} (samples to step {reached})",
            got[j],
            want[j]
        );
    }
}

/// Goal: a state saved inside the gates gives, restored, the same outputs
/// bit for bit as the run it was saved from, in the same and in a new
/// instance.
/// Setup: the small scene, communication steps of 0.5 us to 30 us (inside
/// both gates: probe 2's wave arrived at about 24 us); the state saved and
/// serialized; 30 more steps recording every output (the old and the new);
/// the state restored in the same instance, and deserialized into a new
/// one, each running the 30 steps again.
/// Reference: every output at every point equal bit for bit.
#[test]
fn a_restored_state_gives_the_same_levels_bit_for_bit() {
    let all: Vec<u32> = OUTPUTS.iter().chain(&V).chain(&H).copied().collect();
    let record = |inst: &Inst| -> Vec<u64> {
        let mut t = 30e-6;
        let mut bits = Vec::new();
        for _ in 0..30 {
            assert_eq!(inst.step(t, 0.5e-6), fmi2OK, "{:?}", inst.records());
            t += 0.5e-6;
            bits.extend(reals(inst, &all).iter().map(|x| x.to_bits()));
        }
        bits
    };
    let a = instantiate("saved");
    a.init(&setup());
    a.run(0.0, 0.5e-6, 60);
    let (mut st, blob) = a.save_serialized();
    let h = reals(&a, &H);
    assert!(h.iter().all(|x| *x > LEVEL_FLOOR_DB), "mid-gate: {h:?}");
    let straight = record(&a);
    assert_eq!(a.set_state(st), fmi2OK, "{:?}", a.records());
    assert_eq!(record(&a), straight, "restored in the same instance");
    assert_eq!(a.free_state(&mut st), fmi2OK);
    let b = instantiate("restored");
    b.init(&setup());
    let mut restored = b.deserialize_new(&blob);
    assert_eq!(b.set_state(restored), fmi2OK, "{:?}", b.records());
    assert_eq!(record(&b), straight, "deserialized into a new instance");
    assert_eq!(b.free_state(&mut restored), fmi2OK);
}

/// Goal: a gate that is no span of time, or outside the table's range, is
/// refused naming the parameter and its range.
/// Setup: (a) probe2.gateStart = 50 us, after probe2's default end, then
/// exitInit; (b) fmi2SetReal probe.gateEnd = 2000 s.
/// Reference: (a) fmi2Error from exitInit naming probe2.gateEnd and the
/// allowed range (probe2.gateStart, 1000] s; (b) fmi2Error naming the
/// range [0, 1000] s.
#[test]
fn gates_out_of_range_are_refused_naming_the_range() {
    let inst = instantiate("bad gate");
    assert_eq!(inst.setup_experiment(0.0, Some(1e-6)), fmi2OK);
    assert_eq!(inst.enter_init(), fmi2OK);
    inst.set_parameters(&Setup::small(1e-6).real(vr::PROBE2_GATE_START, 5e-5));
    assert_eq!(inst.exit_init(), fmi2Error);
    assert!(
        inst.logged_error(&["probe2.gateEnd", "allowed range (probe2.gateStart, 1000] s"]),
        "{:?}",
        inst.records()
    );
    let inst = instantiate("bad gate end");
    assert_eq!(inst.setup_experiment(0.0, Some(1e-6)), fmi2OK);
    assert_eq!(inst.enter_init(), fmi2OK);
    assert_eq!(inst.set_reals(&[vr::PROBE_GATE_END], &[2e3]), fmi2Error);
    assert!(
        inst.logged_error(&["probe.gateEnd", "allowed range [0, 1000] s"]),
        "{:?}",
        inst.records()
    );
}
