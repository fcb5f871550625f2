//! The MpsCrack FMU under fire: randomised FMI 2.0 call sequences through
//! the C API (the libloading importer of tests/fmu_common), and several
//! instances stepping in parallel threads.
//!
//! Every call is checked against an oracle of the co-simulation state
//! machine that uses the allowed-state table of fmi-export/src/state.rs
//! ([`Func::allows`]) and the layer's documented transitions
//! (fmi-export/src/lib.rs): an illegal call returns fmi2Error, logs
//! "illegal call sequence" and leaves the state unchanged (the oracle then
//! predicts the legality of every later call from the unchanged state, so
//! a state change shows up as a mismatch); argument errors leave it
//! unchanged too; life-cycle errors move to Error. No call may crash,
//! return fmi2Fatal (a panic) or a status outside fmi2OK..fmi2Error, take
//! longer than a few seconds, or return fmi2Error without logging an error.
//!
//! The scene is kept tiny so no call can take long: mesh.spacing = 2 mm
//! (and crack.length = 6 mm, at least 2 l0) is set right after every
//! instantiation and reset (26 x 51 particles), the
//! values the fuzzer sets keep the time step within ~20-170 ns and the
//! particle count below ~2,000, and every step size is either a few
//! internal steps or so large that the model refuses it (more than 1e11
//! particle updates). Corrupted and foreign state blobs are tested in
//! tests/fmu_api/; here only the FMU's own blobs are round-tripped.
//!
//! `ops` holds the operations and their strategies, `oracle` the harness
//! that checks each call.

#[path = "../fmu_common/mod.rs"]
mod fmu_common;

mod ops;
mod oracle;

use fmu_common::*;
use ops::sequence;
use oracle::Harness;
use proptest::prelude::*;
use std::time::Duration;

/// The fuzzer's lattice spacing [m].
const FUZZ_SPACING: f64 = 2e-3;
/// No call may take longer (a hang shows as a failure, not a stuck CI).
const MAX_CALL: Duration = Duration::from_secs(10);

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 96,
        failure_persistence: None,
        .. ProptestConfig::default()
    })]

    /// Goal: any sequence of FMI calls with any arguments is survived:
    /// documented statuses, illegal calls refused without a state change,
    /// every error logged, outputs finite after every successful step, no
    /// crash, no hang.
    /// Setup: [`sequence`], one instance (re-instantiated by some
    /// sequences), the collecting logger; saved states are freed at the
    /// end.
    /// Reference: the allowed-state table of fmi-export/src/state.rs and
    /// the transitions documented in fmi-export/src/lib.rs (the oracle in
    /// [`Harness::apply`]). Tolerance: exact statuses; 10 s per call.
    #[test]
    fn random_call_sequences_are_survived(ops in sequence()) {
        let mut h = Harness::new();
        for op in &ops {
            h.apply(op)?;
        }
        h.free_all();
    }
}

// ---------------------------------------------------------------------------
// Parallel instances
// ---------------------------------------------------------------------------

/// One instance's run: `n` steps of `h`, a state saved at step n / 3 and
/// restored after step 2 n / 3 (the continuation recorded twice).
fn scripted(setup: &Setup, h: f64, n: usize) -> Vec<(f64, Outputs)> {
    let inst = instantiate("par");
    inst.init(setup);
    let mut out = inst.run(0.0, h, n / 3);
    let mut state: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(inst.get_state(&mut state), fmi2OK);
    let t = out.last().unwrap().0;
    out.extend(inst.run(t, h, n / 3));
    assert_eq!(inst.set_state(state), fmi2OK);
    out.extend(inst.run(t, h, n - n / 3));
    assert_eq!(inst.free_state(&mut state), fmi2OK);
    out
}

/// Goal: several instances stepping in parallel threads give, bit for bit,
/// what each gives alone (no shared mutable state, also with the engine's
/// own worker threads and FMU states in use).
/// Setup: four scenes (the small scene of tests/fmu_api with the crack; the
/// current-configuration form; no crack with 2 worker threads; direct
/// drive mode), 150 steps of 40 ns each with a state saved and restored on
/// the way; first one after the other, then all four at once in four
/// threads, twice.
/// Reference: the sequential runs. Tolerance: bitwise.
#[test]
fn parallel_instances_match_serial_runs() {
    let (h, n) = (4e-8, 150);
    let setups = [
        Setup::small(1e-5),
        Setup::small(1e-5).integer(vr::SOLVER_GEOMETRY, 2),
        Setup::small(1e-5)
            .boolean(vr::CRACK_ENABLED, false)
            .integer(vr::SOLVER_THREADS, 2),
        Setup::small(1e-5).integer(vr::DRIVE_MODE, 2),
    ];
    let serial: Vec<_> = setups.iter().map(|s| scripted(s, h, n)).collect();
    for round in 0..2 {
        let parallel: Vec<_> = std::thread::scope(|sc| {
            let handles: Vec<_> = setups
                .iter()
                .map(|s| sc.spawn(move || scripted(s, h, n)))
                .collect();
            handles.into_iter().map(|j| j.join().unwrap()).collect()
        });
        for (k, (a, b)) in parallel.iter().zip(&serial).enumerate() {
            assert_bitwise(a, b, &format!("scene {k}, parallel round {round}"));
        }
    }
}

/// Goal: a state saved before fmi2ExitInitializationMode, while the
/// parameters are not yet consistent, survives serialization (found by the
/// fuzzer: deserialization validated the saved scene and refused it,
/// although fmi2SetFMUstate accepts the same state).
/// Setup: mesh.spacing = 2 mm in Instantiated, where the paper's 2 mm
/// crack is shorter than 2 l0 (exitInit would refuse it); get, serialize,
/// deserialize, set; then fix crack.length and initialize.
/// Reference: the same sequence without serialization. Tolerance: exact
/// statuses; the restored instance initializes and steps.
#[test]
fn a_state_saved_before_initialization_round_trips() {
    let inst = instantiate("early");
    assert_eq!(inst.set_reals(&[vr::MESH_SPACING], &[FUZZ_SPACING]), fmi2OK);
    let (mut state, blob) = inst.save_serialized();
    let other = instantiate("early copy");
    let mut copy: fmi2FMUstate = std::ptr::null_mut();
    let s = other.deserialize(&blob, &mut copy);
    assert_eq!(s, fmi2OK, "{:?}", other.records());
    assert_eq!(other.set_state(copy), fmi2OK, "{:?}", other.records());
    assert_eq!(other.set_reals(&[vr::CRACK_LENGTH], &[0.006]), fmi2OK);
    assert_eq!(other.setup_experiment(0.0, None), fmi2OK);
    assert_eq!(other.enter_init(), fmi2OK);
    assert_eq!(other.real(vr::MESH_SPACING), FUZZ_SPACING);
    assert!(ok_or_warning(other.exit_init()), "{:?}", other.records());
    assert_eq!(other.step(0.0, 1e-7), fmi2OK);
    assert_eq!(other.free_state(&mut copy), fmi2OK);
    assert_eq!(inst.free_state(&mut state), fmi2OK);
}
