//! The call patterns of the FMI importers that do not install on a fresh
//! machine, or that abort their host on a status they do not expect,
//! replayed through the C ABI (tests/fmu_common loads the built cdylib).
//!
//! - OMSimulator 3 (ComponentFMUCS): start values set right after
//!   fmi2Instantiate, fmi2SetupExperiment with a tolerance and no stop
//!   time, and any status other than fmi2OK from setupExperiment,
//!   enterInitializationMode, exitInitializationMode or fmi2Terminate is a
//!   failure; a NaN or infinite fmi2GetReal is an error too. Its Python
//!   package downloads its binaries from outside the package registry at
//!   install time, so this replay stands in for it (README, importers).
//! - libcosim: reads every variable after fmi2EnterInitializationMode and
//!   throws (aborting a Python host) on any status but fmi2OK. The test
//!   command also runs the FMU through libcosimpy itself
//!   (tests/python/test_importers.py); this replay checks the same at the C
//!   level, every variable of the model description included.

mod fmu_common;

use fmu_common::*;
use model_description::{Causality, Kind, Variable, VARIABLES};

/// Asserts that no message of status fmi2Warning or worse was logged.
#[track_caller]
fn no_warning_logged(inst: &Inst, what: &str) {
    let bad: Vec<_> = inst
        .records()
        .into_iter()
        .filter(|r| r.status != fmi2OK)
        .map(|r| (r.status, r.category.clone(), r.text()))
        .collect();
    assert!(bad.is_empty(), "{what}: {bad:?}");
}

/// Reads `v` with the getter of its kind; returns the status and, for a
/// Real, its value.
fn read(inst: &Inst, v: &Variable) -> (fmi2Status, Option<f64>) {
    match v.kind {
        Kind::Real => {
            let (s, x) = inst.get_reals(&[v.vr]);
            (s, Some(x[0]))
        }
        Kind::Integer => (inst.get_integers(&[v.vr]).0, None),
        Kind::Boolean => (inst.get_booleans(&[v.vr]).0, None),
        Kind::String => (inst.get_strings(&[v.vr]).0, None),
    }
}

/// Reads every variable of the model description and asserts fmi2OK and a
/// finite value for every Real.
#[track_caller]
fn read_every_variable(inst: &Inst, when: &str) {
    for v in VARIABLES {
        let (s, x) = read(inst, v);
        assert_eq!(
            s,
            fmi2OK,
            "{when}: reading {}: {:?}",
            v.name,
            inst.records()
        );
        if let Some(x) = x {
            assert!(x.is_finite(), "{when}: {} = {x}", v.name);
        }
    }
}

/// Goal: the defaults and the parameter sets the README documents
/// initialize with fmi2OK (OMSimulator fails on anything else).
/// Setup: for each set, instantiate, setupExperiment(0, 55 us), enterInit,
/// the parameters, exitInit, one communication step of 0.1 us.
/// Sets: the defaults (the paper's scene at l0 = 0.125 mm, its crack at
/// x3 = 37.5 mm on a particle row), l0 = 0.25 and 0.5 mm, the automatic
/// spacing (l0 = 0) at one harmonic, no crack, formulation 2 at 0.25 mm,
/// formulation 3 at 0.5 mm, the current configuration at 0.5 mm, single
/// precision.
/// Reference: exitInit and the step return fmi2OK and nothing is logged
/// with a status above fmi2OK; the crack's placement on the lattice is
/// logged as advice (logAdvice, fmi2OK).
#[test]
fn defaults_and_documented_sets_initialize_with_ok() {
    let sets: Vec<(&str, Setup)> = vec![
        ("defaults", Setup::none()),
        (
            "the paper's method",
            Setup::none()
                .integer(vr::SOLVER_FORMULATION, 1)
                .boolean(vr::SOLVER_SINGLE_PRECISION, false),
        ),
        (
            "l0 = 0.25 mm",
            Setup::none().real(vr::MESH_SPACING, 0.25e-3),
        ),
        ("l0 = 0.5 mm", Setup::none().real(vr::MESH_SPACING, 0.5e-3)),
        (
            "automatic spacing",
            Setup::none()
                .real(vr::MESH_SPACING, 0.0)
                .integer(vr::MESH_HARMONICS, 1),
        ),
        (
            "no crack",
            Setup::none()
                .boolean(vr::CRACK_ENABLED, false)
                .real(vr::MESH_SPACING, 0.5e-3),
        ),
        (
            "formulation 2",
            Setup::none()
                .integer(vr::SOLVER_FORMULATION, 2)
                .real(vr::MESH_SPACING, 0.25e-3),
        ),
        (
            "formulation 3",
            Setup::none()
                .integer(vr::SOLVER_FORMULATION, 3)
                .real(vr::MESH_SPACING, 0.5e-3),
        ),
        (
            "current configuration",
            Setup::none()
                .integer(vr::SOLVER_GEOMETRY, 2)
                .integer(vr::SOLVER_FORMULATION, 1)
                .real(vr::MESH_SPACING, 0.5e-3),
        ),
        (
            "single precision",
            Setup::none()
                .boolean(vr::SOLVER_SINGLE_PRECISION, true)
                .real(vr::MESH_SPACING, 0.5e-3),
        ),
    ];
    for (what, setup) in sets {
        let inst = instantiate("defaults");
        assert_eq!(inst.set_debug_logging(true, &[]), fmi2OK);
        assert_eq!(inst.setup_experiment(0.0, Some(55e-6)), fmi2OK, "{what}");
        assert_eq!(inst.enter_init(), fmi2OK, "{what}");
        inst.set_parameters(&setup);
        assert_eq!(inst.exit_init(), fmi2OK, "{what}: {:?}", inst.records());
        assert_eq!(inst.step(0.0, 1e-7), fmi2OK, "{what}: {:?}", inst.records());
        no_warning_logged(&inst, what);
        // Formulation 1 keeps the lattice and moves the crack between two
        // rows (advice); the defaults' formulation 3 puts it on the row
        // at 0.0375 m, where it already is (no advice needed).
        if what == "the paper's method" {
            assert!(
                inst.records().iter().any(|r| r.category == "logAdvice"
                    && r.text().contains("crack.x3 = 0.0375 m")
                    && r.text().contains("midway between two particle rows")),
                "{:?}",
                inst.records()
            );
        }
    }
}

/// Goal: libcosim's pattern works: every variable is read in
/// Initialization Mode, the calculated parameters too.
/// Setup: instantiate, setupExperiment(0, 20 us), enterInit, l0 = 1 mm and
/// the crack; every variable of the model description read; exitInit;
/// every variable read again; 10 steps of 20 ns; every variable again.
/// Reference: every call fmi2OK, every Real finite; the calculated
/// parameters read in Initialization Mode are the simulation's after
/// exitInit (bit for bit: the simulation built for the early read is the
/// one that runs).
#[test]
fn libcosim_reads_every_variable_in_initialization_mode() {
    let inst = instantiate("libcosim");
    assert_eq!(inst.setup_experiment(0.0, Some(2e-5)), fmi2OK);
    assert_eq!(inst.enter_init(), fmi2OK);
    inst.set_parameters(&Setup::small(2e-5));
    read_every_variable(&inst, "initialization mode");
    let calculated: Vec<u32> = VARIABLES
        .iter()
        .filter(|v| v.causality == Causality::CalculatedParameter && v.kind == Kind::Real)
        .map(|v| v.vr)
        .collect();
    let (s, early) = inst.get_reals(&calculated);
    assert_eq!(s, fmi2OK);
    assert_eq!(inst.exit_init(), fmi2OK, "{:?}", inst.records());
    read_every_variable(&inst, "after exitInit");
    let (_, late) = inst.get_reals(&calculated);
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&early), bits(&late), "{calculated:?}");
    let mut t = 0.0;
    for _ in 0..10 {
        assert_eq!(inst.step(t, 2e-8), fmi2OK, "{:?}", inst.records());
        t += 2e-8;
    }
    read_every_variable(&inst, "after 10 steps");
    no_warning_logged(&inst, "libcosim pattern");
}

/// Goal: a calculated parameter read in Initialization Mode follows the
/// parameters set after it was read (it is recomputed, not stale).
/// Setup: enterInit; l0 = 1 mm; read solver.timeStep, solver.stabilityLimit
/// and mesh.particles; set l0 = 0.5 mm; read them again; exitInit.
/// Reference: after the change, mesh.particles = 101 x 201 and both times
/// halve (the lattice operator scales as 1 / l0^2, so its stability limit
/// scales as l0); after exitInit the values equal the last ones read.
/// Tolerance: the halving of the stability limit to 2 % (the largest
/// eigenvalue of a finite lattice with free faces differs a little between
/// lattice sizes, and the power iteration converges to a tolerance); a
/// stale value would be off by a factor 2.
#[test]
fn calculated_parameters_follow_later_settings() {
    let inst = instantiate("recompute");
    assert_eq!(inst.setup_experiment(0.0, Some(2e-5)), fmi2OK);
    assert_eq!(inst.enter_init(), fmi2OK);
    inst.set_parameters(&Setup::small(2e-5));
    let read = |inst: &Inst| {
        let (s, r) = inst.get_reals(&[vr::SOLVER_TIME_STEP, vr::SOLVER_STABILITY_LIMIT]);
        assert_eq!(s, fmi2OK, "{:?}", inst.records());
        let (s, n) = inst.get_integers(&[vr::MESH_PARTICLES]);
        assert_eq!(s, fmi2OK, "{:?}", inst.records());
        (r[0], r[1], n[0])
    };
    let (dt1, lim1, n1) = read(&inst);
    assert_eq!(n1, PARTICLES);
    assert_eq!(
        inst.set_reals(&[vr::MESH_SPACING], &[SPACING / 2.0]),
        fmi2OK
    );
    let (dt2, lim2, n2) = read(&inst);
    assert_eq!(n2, 101 * 201);
    assert!(((dt2 - dt1 / 2.0) / dt2).abs() < 1e-12, "{dt1:e} {dt2:e}");
    assert!(
        ((lim2 - lim1 / 2.0) / lim2).abs() < 0.02,
        "{lim1:e} {lim2:e}"
    );
    assert_eq!(inst.exit_init(), fmi2OK, "{:?}", inst.records());
    assert_eq!(read(&inst), (dt2, lim2, n2));
}

/// Goal: OMSimulator's sequence for a co-simulation FMU runs.
/// Setup (ComponentFMUCS, as OMSimulator 3 calls it): fmi2Instantiate
/// without a resource location, start values set in the Instantiated state
/// (l0 = 1 mm, the crack, probe A at 90 mm), setupExperiment with a
/// relative tolerance of 1e-4 and no stop time, enterInit, every variable
/// read for the result file, exitInit, doStep(t, h, true) in steps of
/// 0.1 us to 5 us with the outputs read after each, terminate; then
/// fmi2Reset, setupExperiment, enterInit, exitInit again, and free.
/// Reference: every status fmi2OK (OMSimulator takes anything else from
/// these calls as a failure) and every Real finite (a NaN or infinite
/// getReal is an error there); the second run after reset gives the same
/// outputs as the first, bit for bit.
#[test]
fn omsimulator_call_sequence() {
    let mut inst = instantiate_with(InstantiateArgs {
        name: Some("oms"),
        resources: None,
        ..args()
    });
    assert!(!inst.c.is_null(), "{:?}", inst.records());
    let start = Setup::small(5e-6);
    let run = |inst: &Inst| {
        inst.set_parameters(&start);
        assert_eq!(inst.setup_experiment_with(Some(1e-4), 0.0, None), fmi2OK);
        assert_eq!(inst.enter_init(), fmi2OK, "{:?}", inst.records());
        read_every_variable(inst, "initialization mode");
        assert_eq!(inst.exit_init(), fmi2OK, "{:?}", inst.records());
        let (h, n) = (1e-7, 50);
        let mut t = 0.0;
        let mut out = Vec::new();
        for _ in 0..n {
            assert_eq!(inst.step(t, h), fmi2OK, "{:?}", inst.records());
            t += h;
            let o = inst.outputs();
            assert!(o.iter().all(|x| x.is_finite()), "{o:?}");
            out.push(o);
        }
        out
    };
    let first = run(&inst);
    assert_eq!(inst.terminate(), fmi2OK);
    assert_eq!(inst.reset(), fmi2OK);
    let second = run(&inst);
    assert_eq!(inst.terminate(), fmi2OK);
    no_warning_logged(&inst, "OMSimulator sequence");
    let bits = |v: &[Outputs]| {
        v.iter()
            .flat_map(|o| o.iter().map(|x| x.to_bits()))
            .collect::<Vec<_>>()
    };
    assert_eq!(bits(&first), bits(&second));
    inst.free();
}
