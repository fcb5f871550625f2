//! The MpsCrack FMU driven through its C symbols the way importers do: the
//! built cdylib is loaded with libloading (see tests/fmu_common) and every
//! call goes through the FMI 2.0 C ABI.
//!
//! The scene is kept small so the whole file runs in a few seconds: l0 =
//! 1 mm (51 x 101 particles, dt = 33.9 ns; exitInit logs advice about the
//! particles per wavelength and returns fmi2OK), stop times of 5-20 us.
//! Probe A is moved from the bottom face up to x3 = 90 mm, 10 mm below the
//! driven top face, so the wave reaches it after ~3.3 us (C33 wave speed
//! 3072 m/s).

mod fmu_common;

use fmu_common::*;
use std::f64::consts::PI;
use std::ffi::{CStr, CString};

/// The drive amplitude's start value [m] (modelDescription).
const A: f64 = 1e-8;
/// The burst frequency's start value [Hz].
const F: f64 = 1e6;

fn assert_finite(o: &Outputs, t: f64) {
    for (j, x) in o.iter().enumerate() {
        assert!(x.is_finite(), "{} = {x} at t = {t:e}", OUTPUT_NAMES[j]);
    }
}

/// Asserts `status` is fmi2Error and the log has the layer's
/// "fmi2Xxx: illegal call sequence" error; clears the log.
#[track_caller]
fn assert_illegal(inst: &Inst, status: fmi2Status, func: &str) {
    assert_eq!(status, fmi2Error, "{func} returned {status}");
    let needle = format!("{func}: illegal call sequence");
    assert!(
        inst.logged_error(&[&needle]),
        "{needle} not logged: {:?}",
        inst.records()
    );
    inst.clear_log();
}

/// Asserts `status` is fmi2Error and one logged error holds every needle;
/// clears the log.
#[track_caller]
fn assert_error_logged(inst: &Inst, status: fmi2Status, needles: &[&str]) {
    assert_eq!(status, fmi2Error, "expected fmi2Error for {needles:?}");
    assert!(
        inst.logged_error(needles),
        "no logged error with {needles:?}: {:?}",
        inst.records()
    );
    inst.clear_log();
}

// ---------------------------------------------------------------------------
// 1. The normal life cycle
// ---------------------------------------------------------------------------

/// Goal: the life cycle an importer runs works end to end and gives sane
/// values.
/// Setup: instantiate (CoSimulation, a file:///tmp resource location),
/// setupExperiment(0, stop 20 us), enterInit, mesh.spacing = 1 mm,
/// crack.enabled, probe.x3 = 90 mm, exitInit, 1000 doSteps of h = 20 ns,
/// getReal of every output and calculated parameter, terminate, free.
/// Reference: mesh.particles = 51 x 101; solver.timeStep = courant l0 /
/// sqrt(C11 / rho) (the closed form of the modelDescription);
/// solver.stabilityLimit > solver.timeStep; drive.u3 is the burst
/// -A sin(2 pi f t) of eq. (10) for t < 5 cycles and exactly 0 after; the
/// wave reaches probe A (10 mm below the drive) after ~3.3 us.
/// Tolerance: timeStep to 1e-14 relative; drive.u3 to 1e-12 A against the
/// burst sampled on the grid n dt and interpolated linearly at t, and to
/// 2 pi f dt A = 21 % of A against the analytic burst (the largest error is
/// where the burst is cut between two grid points; elsewhere it is
/// A (2 pi f dt)^2 / 8 = 0.57 % of A); probe.u3 below 1e-3 of its peak
/// before 1.5 us and a peak above 5 % of A.
#[test]
fn normal_life_cycle() {
    let mut inst = instantiate("life");
    assert_eq!(inst.setup_experiment(0.0, Some(2e-5)), fmi2OK);
    assert_eq!(inst.enter_init(), fmi2OK);
    inst.set_parameters(&Setup::small(2e-5));
    // Calculated parameters are readable in initialization mode, the
    // stability limit too (measured then, and kept for exitInit).
    assert_eq!(
        inst.get_integers(&[vr::MESH_PARTICLES]),
        (fmi2OK, vec![PARTICLES])
    );
    let (s, early) = inst.get_reals(&[vr::SOLVER_STABILITY_LIMIT, vr::SOLVER_TIME_STEP]);
    assert_eq!(s, fmi2OK, "{:?}", inst.records());
    assert_eq!(
        inst.set_debug_logging(true, &["logStatusWarning", "logScene", "logAdvice"]),
        fmi2OK
    );
    // A coarse spacing is advice, logged with fmi2OK: exitInit returns OK.
    assert_eq!(inst.exit_init(), fmi2OK, "{:?}", inst.records());
    assert!(
        inst.records().iter().any(|r| r.status == fmi2OK
            && r.category == "logAdvice"
            && r.text().contains("mesh.spacing = 0.001 m")
            && r.text().contains("particles per wavelength")),
        "{:?}",
        inst.records()
    );
    assert_eq!(
        inst.get_reals(&[vr::SOLVER_STABILITY_LIMIT, vr::SOLVER_TIME_STEP]),
        (fmi2OK, early),
        "the values read in initialization mode are those of the simulation"
    );
    assert!(inst.logged(&["51 x 101 = 5151 particles"]));
    inst.clear_log();

    let dt = inst.real(vr::SOLVER_TIME_STEP);
    // The default Courant number 0.6.
    let closed_form = 0.6 * SPACING / (125.5e9f64 / 1600.0).sqrt();
    assert!(
        ((dt - closed_form) / closed_form).abs() < 1e-14,
        "dt = {dt:e}"
    );
    let limit = inst.real(vr::SOLVER_STABILITY_LIMIT);
    assert!(
        limit.is_finite() && limit > dt,
        "limit {limit:e}, dt {dt:e}"
    );
    assert_eq!(
        inst.get_integers(&[vr::MESH_PARTICLES]),
        (fmi2OK, vec![PARTICLES])
    );
    assert_eq!(inst.real(vr::MESH_SPACING), SPACING);
    assert_eq!(
        inst.get_booleans(&[vr::CRACK_ENABLED]),
        (fmi2OK, vec![fmi2True])
    );
    let at_start = inst.outputs();
    assert_finite(&at_start, 0.0);

    let h = 2e-8;
    let run = inst.run(0.0, h, 1000);
    let (t_end, last) = *run.last().unwrap();
    assert!((t_end - 2e-5).abs() < 1e-15);
    let peak = run.iter().map(|(_, o)| o[1].abs()).fold(0.0, f64::max);
    assert!(peak > 0.05 * A, "probe.u3 peak {peak:e}");
    for (t, o) in &run {
        assert_finite(o, *t);
        if *t < 1.5e-6 {
            assert!(o[1].abs() < 1e-3 * peak, "probe.u3 = {:e} at {t:e}", o[1]);
        }
        // The burst on the grid n dt, interpolated linearly at t.
        let burst = |n: f64| {
            let alpha = n * dt * F;
            if alpha <= 5.0 {
                -A * (2.0 * PI * alpha).sin()
            } else {
                0.0
            }
        };
        let n1 = (t / dt - 1e-9).ceil();
        let a = (t - (n1 - 1.0) * dt) / dt;
        let want = burst(n1 - 1.0) + (burst(n1) - burst(n1 - 1.0)) * a;
        assert!(
            (o[6] - want).abs() < 1e-12 * A,
            "drive.u3 {:e} at {t:e}",
            o[6]
        );
        let analytic = if *t <= 5e-6 {
            -A * (2.0 * PI * F * t).sin()
        } else {
            0.0
        };
        let cut = 2.0 * PI * F * dt * A;
        assert!(
            (o[6] - analytic).abs() < cut,
            "drive.u3 {:e} at {t:e}",
            o[6]
        );
        if *t > 5e-6 + dt {
            assert_eq!(o[6], 0.0, "drive.u3 after the burst at {t:e}");
        }
        assert!((0.0..=1.0).contains(&o[5]), "contactRatio {}", o[5]);
    }
    let (s, t) = inst.real_status(fmi2LastSuccessfulTime);
    assert_eq!((s, t.to_bits()), (fmi2OK, t_end.to_bits()));

    assert_eq!(inst.terminate(), fmi2OK);
    // Values stay readable after fmi2Terminate and do not change.
    let after = inst.outputs();
    for j in 0..7 {
        assert_eq!(after[j].to_bits(), last[j].to_bits(), "{}", OUTPUT_NAMES[j]);
    }
    assert_eq!(inst.real(vr::SOLVER_TIME_STEP), dt);
    assert!(inst.records().is_empty(), "{:?}", inst.records());
    inst.free();
}

// ---------------------------------------------------------------------------
// 2. The call sequence
// ---------------------------------------------------------------------------

/// Goal: every call out of order is refused with fmi2Error and the logged
/// "illegal call sequence", without changing the state (the legal sequence
/// goes on afterwards); a fixed parameter set after exitInit is refused
/// naming it, and the instance keeps stepping.
/// Setup: the small scene; the table of fmi-export/src/state.rs (getReal is
/// illegal in Instantiated and legal after terminate).
/// Reference: the FMI 2.0.4 co-simulation state machine (section 4.2.4).
/// Tolerance: exact statuses and message fragments.
#[test]
fn illegal_call_sequences() {
    let inst = instantiate("seq");
    let setup = Setup::small(1e-5);
    // Instantiated.
    assert_illegal(&inst, inst.step(0.0, 1e-8), "fmi2DoStep");
    assert_illegal(&inst, inst.exit_init(), "fmi2ExitInitializationMode");
    assert_illegal(&inst, inst.terminate(), "fmi2Terminate");
    assert_illegal(&inst, inst.get_reals(&OUTPUTS).0, "fmi2GetReal");
    assert_illegal(
        &inst,
        inst.get_integers(&[vr::MESH_PARTICLES]).0,
        "fmi2GetInteger",
    );
    assert_illegal(
        &inst,
        inst.real_status(fmi2LastSuccessfulTime).0,
        "fmi2GetRealStatus",
    );
    assert_illegal(&inst, inst.cancel_step(), "fmi2CancelStep");
    // Parameters may be set before setupExperiment.
    assert_eq!(inst.set_reals(&[vr::MESH_SPACING], &[SPACING]), fmi2OK);
    assert_eq!(inst.setup_experiment(0.0, Some(setup.stop)), fmi2OK);
    assert_eq!(inst.enter_init(), fmi2OK);
    // Initialization mode.
    assert_illegal(
        &inst,
        inst.setup_experiment(0.0, None),
        "fmi2SetupExperiment",
    );
    assert_illegal(&inst, inst.enter_init(), "fmi2EnterInitializationMode");
    assert_illegal(&inst, inst.step(0.0, 1e-8), "fmi2DoStep");
    assert_illegal(&inst, inst.terminate(), "fmi2Terminate");
    assert_eq!(inst.real(vr::MESH_SPACING), SPACING);
    inst.set_parameters(&setup);
    assert!(ok_or_warning(inst.exit_init()));
    // Step complete.
    assert_illegal(&inst, inst.exit_init(), "fmi2ExitInitializationMode");
    assert_illegal(&inst, inst.enter_init(), "fmi2EnterInitializationMode");
    assert_illegal(
        &inst,
        inst.setup_experiment(0.0, None),
        "fmi2SetupExperiment",
    );
    assert_illegal(&inst, inst.cancel_step(), "fmi2CancelStep");
    let h = 1e-7;
    assert_eq!(inst.step(0.0, h), fmi2OK);
    // A fixed parameter after exitInit: refused, naming it; state unchanged.
    let s = inst.set_reals(&[vr::MESH_SPACING], &[0.5e-3]);
    assert_error_logged(&inst, s, &["'mesh.spacing'", "fixed parameter"]);
    assert_eq!(inst.real(vr::MESH_SPACING), SPACING);
    let s = inst.set_booleans(&[vr::CRACK_ENABLED], &[fmi2False]);
    assert_error_logged(&inst, s, &["'crack.enabled'", "fixed parameter"]);
    // Outputs and calculated parameters are never settable.
    let s = inst.set_reals(&[vr::PROBE_U3], &[1.0]);
    assert_error_logged(&inst, s, &["'probe.u3'", "computed by the FMU"]);
    let s = inst.set_reals(&[vr::SOLVER_TIME_STEP], &[1e-9]);
    assert_error_logged(&inst, s, &["'solver.timeStep'", "computed by the FMU"]);
    // The instance goes on.
    assert_eq!(inst.step(h, h), fmi2OK, "{:?}", inst.records());
    assert_eq!(inst.set_reals(&[vr::DRIVE_AMPLITUDE], &[2e-8]), fmi2OK);
    assert_eq!(inst.step(2.0 * h, h), fmi2OK);
    assert_eq!(inst.terminate(), fmi2OK);
    // Terminated: values readable, nothing else but reset/free/state.
    assert_eq!(inst.get_reals(&OUTPUTS).0, fmi2OK);
    assert_eq!(inst.real_status(fmi2LastSuccessfulTime).0, fmi2OK);
    assert_illegal(&inst, inst.step(3.0 * h, h), "fmi2DoStep");
    assert_illegal(&inst, inst.terminate(), "fmi2Terminate");
    assert_illegal(&inst, inst.exit_init(), "fmi2ExitInitializationMode");
    assert_illegal(
        &inst,
        inst.set_reals(&[vr::DRIVE_AMPLITUDE], &[A]),
        "fmi2SetReal",
    );
    assert_illegal(
        &inst,
        inst.set_input_derivatives(&[vr::DRIVE_AMPLITUDE], &[1], &[0.0]),
        "fmi2SetRealInputDerivatives",
    );
    assert!(inst.records().is_empty());
    // Reset goes back to Instantiated.
    assert_eq!(inst.reset(), fmi2OK);
    assert_illegal(&inst, inst.get_reals(&OUTPUTS).0, "fmi2GetReal");
    assert_eq!(inst.setup_experiment(0.0, Some(setup.stop)), fmi2OK);
    // The Error state (a failed exitInit): only getters, states, reset.
    assert_eq!(inst.enter_init(), fmi2OK);
    inst.set_parameters(&setup.clone().real(vr::MATERIAL_C13, 50e9));
    assert_eq!(inst.exit_init(), fmi2Error);
    inst.clear_log();
    assert_illegal(&inst, inst.step(0.0, h), "fmi2DoStep");
    assert_illegal(&inst, inst.terminate(), "fmi2Terminate");
    assert_illegal(
        &inst,
        inst.set_reals(&[vr::DRIVE_AMPLITUDE], &[A]),
        "fmi2SetReal",
    );
    assert_eq!(inst.real(vr::MATERIAL_C13), 50e9);
    assert_eq!(inst.reset(), fmi2OK);
    inst.init(&setup);
    assert_eq!(inst.step(0.0, h), fmi2OK);
}

// ---------------------------------------------------------------------------
// 3. fmi2Instantiate's arguments
// ---------------------------------------------------------------------------

/// Goal: fmi2Instantiate refuses what it cannot serve with NULL and a
/// logged reason, and accepts a NULL logger.
/// Setup: a wrong GUID, fmuType ModelExchange, NULL and empty instance
/// names, a NULL GUID, a NULL callbacks pointer; then a NULL logger inside
/// valid callbacks, a NULL and an unusable resource location.
/// Reference: FMI 2.0.4 section 2.1.5 (NULL on failure); the layer's
/// messages.
/// Tolerance: exact statuses and message fragments.
#[test]
fn instantiate_arguments() {
    // SAFETY: static strings.
    unsafe {
        assert_eq!(
            CStr::from_ptr((fmu().get_types_platform)()).to_str(),
            Ok("default")
        );
        assert_eq!(CStr::from_ptr((fmu().get_version)()).to_str(), Ok("2.0"));
    }
    let bad = "{00000000-0000-0000-0000-000000000000}";
    let inst = instantiate_with(InstantiateArgs {
        guid: Some(bad),
        ..Default::default()
    });
    assert!(inst.c.is_null());
    assert!(
        inst.logged_error(&["GUID mismatch", guid(), bad]),
        "{:?}",
        inst.records()
    );
    assert_eq!(inst.records()[0].instance, "mps");

    let inst = instantiate_with(InstantiateArgs {
        fmu_type: fmi2ModelExchange,
        ..Default::default()
    });
    assert!(inst.c.is_null());
    assert!(inst.logged_error(&["fmi2ModelExchange is not supported"]));

    let inst = instantiate_with(InstantiateArgs {
        fmu_type: 7,
        ..Default::default()
    });
    assert!(inst.c.is_null());
    assert!(inst.logged_error(&["unknown fmuType 7"]));

    for name in [None, Some("")] {
        let inst = instantiate_with(InstantiateArgs {
            name,
            ..Default::default()
        });
        assert!(inst.c.is_null());
        assert!(inst.logged_error(&["instanceName is NULL or empty"]));
    }

    let inst = instantiate_with(InstantiateArgs {
        guid: None,
        ..Default::default()
    });
    assert!(inst.c.is_null());
    assert!(inst.logged_error(&["fmuGUID is NULL"]));

    // NULL callbacks: nowhere to log to; NULL.
    let name = CString::new("nocb").unwrap();
    let g = CString::new(guid()).unwrap();
    // SAFETY: valid strings; the callbacks pointer is NULL on purpose.
    let c = unsafe {
        (fmu().instantiate)(
            name.as_ptr(),
            fmi2CoSimulation,
            g.as_ptr(),
            std::ptr::null(),
            std::ptr::null(),
            fmi2False,
            fmi2False,
        )
    };
    assert!(c.is_null());

    // A NULL logger inside the callbacks is fine: nothing is logged, errors
    // are still reported by status.
    let inst = instantiate_with(InstantiateArgs {
        logger: false,
        logging_on: true,
        ..Default::default()
    });
    assert!(!inst.c.is_null());
    assert_eq!(inst.step(0.0, 1e-8), fmi2Error);
    inst.init(&Setup::small(1e-6));
    assert_eq!(inst.set_reals(&[vr::MATERIAL_DENSITY], &[-1.0]), fmi2Error);
    assert_eq!(inst.step(0.0, 1e-7), fmi2OK);
    assert!(inst.records().is_empty());

    // NULL resource location: fine (no resources). An unusable one: a
    // logged warning, the instance is created.
    let inst = instantiate_with(InstantiateArgs {
        resources: None,
        ..Default::default()
    });
    assert!(!inst.c.is_null());
    assert!(inst.records().is_empty());
    let inst = instantiate_with(InstantiateArgs {
        resources: Some("http://example.com/resources"),
        logging_on: true,
        ..Default::default()
    });
    assert!(!inst.c.is_null());
    assert!(
        inst.logged(&["fmuResourceLocation not usable"]),
        "{:?}",
        inst.records()
    );

    // Every function with a NULL component: fmi2Error, nothing happens.
    let null = Inst::null();
    assert_eq!(null.setup_experiment(0.0, None), fmi2Error);
    assert_eq!(null.enter_init(), fmi2Error);
    assert_eq!(null.step(0.0, 1e-8), fmi2Error);
    assert_eq!(null.get_reals(&OUTPUTS).0, fmi2Error);
    assert_eq!(null.reset(), fmi2Error);
    drop(null); // fmi2FreeInstance(NULL) is not called; see below.
                // SAFETY: FMI 2.0 allows fmi2FreeInstance(NULL) (a no-op).
    unsafe { (fmu().free_instance)(std::ptr::null_mut()) };
}

// ---------------------------------------------------------------------------
// 4. NULL and empty arguments, unknown value references
// ---------------------------------------------------------------------------

/// Goal: zero-length calls with NULL arrays succeed; NULL arrays with a
/// length, NULL out-pointers and unknown value references are refused
/// (fmi2Error, logged, naming the reference) and leave the instance usable.
/// Setup: the small scene after exitInit.
/// Reference: FMI 2.0.4 section 2.1.7; the layer's argument checks.
/// Tolerance: exact.
#[test]
fn null_and_empty_arguments() {
    let inst = instantiate("args");
    inst.init(&Setup::small(1e-5));
    let f = fmu();
    let (n, nvr) = (std::ptr::null(), std::ptr::null_mut());
    // SAFETY: the NULL arrays are either of length 0 or refused by the
    // layer before use; the non-NULL ones have the stated lengths.
    unsafe {
        assert_eq!((f.get_real)(inst.c, n, 0, nvr), fmi2OK);
        assert_eq!((f.get_integer)(inst.c, n, 0, std::ptr::null_mut()), fmi2OK);
        assert_eq!((f.get_boolean)(inst.c, n, 0, std::ptr::null_mut()), fmi2OK);
        assert_eq!((f.get_string)(inst.c, n, 0, std::ptr::null_mut()), fmi2OK);
        assert_eq!((f.set_real)(inst.c, n, 0, std::ptr::null()), fmi2OK);
        assert_eq!((f.set_integer)(inst.c, n, 0, std::ptr::null()), fmi2OK);
        assert_eq!(
            (f.set_real_input_derivatives)(inst.c, n, 0, std::ptr::null(), std::ptr::null()),
            fmi2OK
        );
        assert!(inst.records().is_empty());

        let one = [vr::PROBE_U3];
        let s = (f.get_real)(inst.c, n, 1, [0.0].as_mut_ptr());
        assert_error_logged(&inst, s, &["fmi2GetReal", "NULL", "nvr = 1"]);
        let s = (f.get_real)(inst.c, one.as_ptr(), 1, nvr);
        assert_error_logged(&inst, s, &["fmi2GetReal", "NULL", "nvr = 1"]);
        let s = (f.set_real)(inst.c, one.as_ptr(), 1, std::ptr::null());
        assert_error_logged(&inst, s, &["fmi2SetReal", "NULL", "nvr = 1"]);
        let s = (f.get_integer)(inst.c, n, 2, [0; 2].as_mut_ptr());
        assert_error_logged(&inst, s, &["fmi2GetInteger", "NULL", "nvr = 2"]);
        let s = (f.get_real_status)(inst.c, fmi2LastSuccessfulTime, std::ptr::null_mut());
        assert_error_logged(&inst, s, &["fmi2GetRealStatus", "value is NULL"]);
        let s = (f.get_fmu_state)(inst.c, std::ptr::null_mut());
        assert_error_logged(&inst, s, &["fmi2GetFMUstate", "FMUstate is NULL"]);
        let s = (f.set_fmu_state)(inst.c, std::ptr::null_mut());
        assert_error_logged(&inst, s, &["fmi2SetFMUstate", "NULL"]);
    }
    // Unknown value references, named.
    let (s, _) = inst.get_reals(&[9999]);
    assert_error_logged(&inst, s, &["unknown value reference 9999"]);
    let s = inst.set_reals(&[9999], &[1.0]);
    assert_error_logged(&inst, s, &["unknown value reference 9999"]);
    // A Real's value reference asked as Integer is unknown for that type.
    let (s, _) = inst.get_integers(&[vr::PROBE_U3]);
    assert_error_logged(&inst, s, &["unknown value reference 101", "Integer"]);
    let (s, _) = inst.get_booleans(&[vr::MESH_SPACING]);
    assert_error_logged(&inst, s, &["unknown value reference 250", "Boolean"]);
    // Values before the unknown reference are written.
    let (s, v) = inst.get_reals(&[vr::MESH_SPACING, 4242, vr::PROBE_U3]);
    assert_error_logged(&inst, s, &["unknown value reference 4242"]);
    assert_eq!(v[0], SPACING);
    // Bad step sizes and times are argument errors: the state is unchanged.
    for (t, h) in [
        (0.0, 0.0),
        (0.0, -1e-8),
        (0.0, f64::NAN),
        (f64::NAN, 1e-8),
        (0.0, f64::INFINITY),
    ] {
        let s = inst.step(t, h);
        assert_error_logged(&inst, s, &["fmi2DoStep"]);
    }
    // Unknown status kinds; the status getters that provide nothing.
    let (s, _) = inst.real_status(99);
    assert_error_logged(&inst, s, &["unknown fmi2StatusKind 99"]);
    assert_eq!(inst.status(fmi2DoStepStatus).0, fmi2Discard);
    assert_eq!(inst.boolean_status(fmi2Terminated), (fmi2OK, fmi2False));
    // Still usable.
    assert_eq!(inst.step(0.0, 1e-7), fmi2OK, "{:?}", inst.records());
    assert_finite(&inst.outputs(), 1e-7);
}

// ---------------------------------------------------------------------------
// 5. Bad parameter values
// ---------------------------------------------------------------------------

/// Goal: a parameter value out of its range is refused by the setter with
/// fmi2Error and a message naming the parameter and its allowed range; the
/// previous value stays. Values that are only wrong together with others
/// are refused at exitInit, naming the parameter to change.
/// Setup: the small scene; one fresh instance per exitInit failure.
/// Reference: the ranges of modelDescription/src/variables.rs; the scene
/// checks of the engine (crack inside the body, positive definite
/// stiffness, time step below the measured stability limit).
/// Tolerance: exact statuses and message fragments.
#[test]
fn bad_parameter_values() {
    let inst = instantiate("bad");
    assert_eq!(inst.setup_experiment(0.0, Some(1e-5)), fmi2OK);
    assert_eq!(inst.enter_init(), fmi2OK);
    let s = inst.set_reals(&[vr::MATERIAL_DENSITY], &[-1.0]);
    assert_error_logged(
        &inst,
        s,
        &["'material.density' = -1", "allowed range [1, 100000] kg/m3"],
    );
    let s = inst.set_reals(&[vr::MESH_RADIUS], &[10.0]);
    assert_error_logged(&inst, s, &["'mesh.radius' = 10", "allowed range [1.01, 4]"]);
    let s = inst.set_integers(&[vr::DRIVE_MODE], &[3]);
    assert_error_logged(&inst, s, &["'drive.mode' = 3", "allowed range [1, 2]"]);
    let s = inst.set_reals(&[vr::MATERIAL_C11], &[f64::NAN]);
    assert_error_logged(
        &inst,
        s,
        &["'material.C11' = NaN", "finite", "allowed range [0, "],
    );
    let s = inst.set_reals(&[vr::MESH_SPACING], &[f64::INFINITY]);
    assert_error_logged(
        &inst,
        s,
        &["'mesh.spacing' = inf", "allowed range [0, 0.01] m"],
    );
    let s = inst.set_reals(&[vr::SOLVER_COURANT], &[3.0]);
    assert_error_logged(
        &inst,
        s,
        &["'solver.courant' = 3", "allowed range [0.001, 2]"],
    );
    let s = inst.set_integers(&[vr::SOLVER_THREADS], &[-1]);
    assert_error_logged(
        &inst,
        s,
        &["'solver.threads' = -1", "allowed range [0, 256]"],
    );
    // Nothing was taken.
    assert_eq!(inst.real(vr::MATERIAL_DENSITY), 1600.0);
    assert_eq!(inst.real(vr::MESH_RADIUS), 2.1);
    assert_eq!(inst.real(vr::MATERIAL_C11), 125.5e9);
    assert_eq!(inst.real(vr::SOLVER_COURANT), 0.6);
    assert_eq!(inst.get_integers(&[vr::DRIVE_MODE]), (fmi2OK, vec![1]));
    // A multi-value call stops at the refused value; the values before it
    // are set.
    let s = inst.set_reals(
        &[vr::MESH_SPACING, vr::MATERIAL_DENSITY, vr::PROBE_X3],
        &[SPACING, 0.0, 0.09],
    );
    assert_error_logged(&inst, s, &["'material.density' = 0"]);
    assert_eq!(inst.real(vr::MESH_SPACING), SPACING);
    assert_eq!(inst.real(vr::PROBE_X3), 0.0);
    // The instance is still in initialization mode and initializes.
    inst.set_parameters(&Setup::small(1e-5));
    assert!(ok_or_warning(inst.exit_init()));

    // Cross-field errors at exitInit: fmi2Error, the Error state, the
    // parameter named; fmi2Reset recovers.
    let cases: Vec<(Setup, Vec<&str>)> = vec![
        (
            Setup::small(1e-5)
                .real(vr::CRACK_X1, 0.049)
                .real(vr::CRACK_LENGTH, 0.004),
            vec!["crack.x1", "leaves the body"],
        ),
        (
            Setup::small(1e-5).real(vr::MATERIAL_C13, 50e9),
            vec![
                "material.C13",
                "not positive definite",
                "|C13| < sqrt(C11 C33)",
            ],
        ),
        (
            Setup::small(1e-5).real(vr::PROBE2_X3, 0.2),
            vec!["probe2.x3", "outside the body"],
        ),
        (
            Setup::small(1e-5).real(vr::CRACK_LENGTH, 1e-3),
            vec!["crack.length", "at least 2 l0"],
        ),
        (
            Setup::small(1e-5).real(vr::GEOMETRY_WIDTH, 0.003),
            vec!["mesh.spacing", "at least 5 across"],
        ),
        (
            Setup::small(1e-5).real(vr::DRIVE_AMPLITUDE, 1e-4),
            vec!["drive.amplitude", "small-strain"],
        ),
    ];
    for (setup, needles) in cases {
        let inst = instantiate("cross");
        assert_eq!(inst.setup_experiment(0.0, Some(setup.stop)), fmi2OK);
        assert_eq!(inst.enter_init(), fmi2OK);
        inst.set_parameters(&setup);
        let s = inst.exit_init();
        let mut all = vec!["fmi2ExitInitializationMode"];
        all.extend(&needles);
        assert_error_logged(&inst, s, &all);
        assert_illegal(&inst, inst.step(0.0, 1e-8), "fmi2DoStep");
        assert_eq!(inst.reset(), fmi2OK);
        inst.init(&Setup::small(1e-5));
        assert_eq!(inst.step(0.0, 1e-7), fmi2OK);
    }
}

/// Goal: a time step above the measured stability limit is refused at
/// exitInit naming solver.courant with an allowed range that is honest:
/// initializing with a courant number inside the range it gives works; a
/// crack penalty too stiff for any time step is refused naming
/// crack.penalty (no courant number could help: the contact stiffness
/// k' m / dt^2 scales with the time step).
/// Setup: the small scene with crack.penalty raised; courant numbers within
/// the interface range [0.001, 1] (3.0 is refused by the setter, see
/// bad_parameter_values).
/// Reference: the engine's stability check (2 % margin below the limit).
/// Tolerance: the suggested maximum courant is used at 99 % of its value.
#[test]
fn stability_limit_at_exit_init() {
    let exit = |setup: &Setup| {
        let inst = instantiate("stab");
        assert_eq!(inst.setup_experiment(0.0, Some(setup.stop)), fmi2OK);
        assert_eq!(inst.enter_init(), fmi2OK);
        inst.set_parameters(setup);
        let s = inst.exit_init();
        (inst, s)
    };
    // A penalty too stiff for every time step (inside the interface's
    // [0, 2], above the bound the elastic stiffness leaves).
    let stiff = Setup::small(1e-5).real(vr::CRACK_PENALTY, 1.99);
    let (inst, s) = exit(&stiff);
    assert_error_logged(&inst, s, &["crack.penalty", "allowed range"]);
    // A courant number above the elastic limit (1.949 for the paper's
    // material, refused above 0.98 of it).
    let fast = Setup::small(1e-5).real(vr::SOLVER_COURANT, 1.95);
    let (inst, s) = exit(&fast);
    assert_error_logged(
        &inst,
        s,
        &["solver.courant", "stability limit", "allowed range (0, "],
    );
    // Close to the penalty's bound, a large courant number fails: the
    // message's range must then be one that works.
    let setup = Setup::small(1e-5)
        .real(vr::CRACK_PENALTY, 1.8)
        .real(vr::SOLVER_COURANT, 1.0);
    let (inst, s) = exit(&setup);
    assert_eq!(s, fmi2Error, "{:?}", inst.records());
    let text = inst
        .records()
        .iter()
        .map(|r| r.text())
        .find(|t| t.contains("solver.courant"))
        .unwrap_or_else(|| panic!("solver.courant not named: {:?}", inst.records()));
    assert!(text.contains("allowed range (0, "), "{text}");
    let max: f64 = text
        .split("allowed range (0, ")
        .nth(1)
        .and_then(|r| r.split(']').next())
        .and_then(|x| x.parse().ok())
        .unwrap_or_else(|| panic!("no maximum in {text}"));
    assert!(max > 0.0 && max < 1.0, "{text}");
    let (inst, s) = exit(&setup.real(vr::SOLVER_COURANT, 0.99 * max));
    assert!(
        ok_or_warning(s),
        "courant {} from '{text}': {:?}",
        0.99 * max,
        inst.records()
    );
    assert!(inst.real(vr::SOLVER_STABILITY_LIMIT) > inst.real(vr::SOLVER_TIME_STEP));
}

// ---------------------------------------------------------------------------
// 6. Non-finite input
// ---------------------------------------------------------------------------

/// Goal: a NaN or infinite input is refused and the instance goes on with
/// the previous input.
/// Setup: the small scene after exitInit; setReal(drive.amplitude, NaN /
/// inf / -inf), then 2e-8 -> doStep.
/// Reference: the input keeps its last value; the run equals one without
/// the refused calls.
/// Tolerance: bitwise.
#[test]
fn non_finite_input_is_refused() {
    let setup = Setup::small(2e-6);
    let reference = {
        let inst = instantiate("ref");
        inst.init(&setup);
        assert_eq!(inst.set_reals(&[vr::DRIVE_AMPLITUDE], &[2e-8]), fmi2OK);
        inst.run(0.0, 1e-7, 20)
    };
    let inst = instantiate("nan");
    inst.init(&setup);
    assert_eq!(inst.set_reals(&[vr::DRIVE_AMPLITUDE], &[2e-8]), fmi2OK);
    for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let s = inst.set_reals(&[vr::DRIVE_AMPLITUDE], &[x]);
        assert_error_logged(&inst, s, &["'drive.amplitude'", "finite"]);
        let s = inst.set_input_derivatives(&[vr::DRIVE_AMPLITUDE], &[1], &[x]);
        assert_error_logged(&inst, s, &["drive.amplitude", "finite"]);
    }
    assert_eq!(inst.real(vr::DRIVE_AMPLITUDE), 2e-8);
    let run = inst.run(0.0, 1e-7, 20);
    assert_bitwise(&run, &reference, "after refused NaN inputs");
}

// ---------------------------------------------------------------------------
// 7. Independent instances
// ---------------------------------------------------------------------------

fn solo(setup: &Setup, amplitude: f64, h: f64, n: usize) -> Vec<(f64, Outputs)> {
    let inst = instantiate("solo");
    inst.init(setup);
    assert_eq!(inst.set_reals(&[vr::DRIVE_AMPLITUDE], &[amplitude]), fmi2OK);
    inst.run(0.0, h, n)
}

/// Goal: instances share nothing: two instances in one process, stepped
/// alternately in one thread and concurrently in two threads, give the
/// outputs each gives alone.
/// Setup: instance a: the small scene with the crack; instance b: without
/// the crack, twice the amplitude; 120 steps of 50 ns.
/// Reference: each scene run alone in one instance.
/// Tolerance: bitwise.
#[test]
fn two_instances_are_independent() {
    let (h, n) = (5e-8, 120);
    let sa = Setup::small(6e-6);
    let sb = Setup::small(6e-6).boolean(vr::CRACK_ENABLED, false);
    let ra = solo(&sa, A, h, n);
    let rb = solo(&sb, 2.0 * A, h, n);
    // Alternating in one thread.
    let a = instantiate("a");
    let b = instantiate("b");
    a.init(&sa);
    b.init(&sb);
    assert_eq!(b.set_reals(&[vr::DRIVE_AMPLITUDE], &[2.0 * A]), fmi2OK);
    let (mut xa, mut xb) = (Vec::new(), Vec::new());
    let (mut ta, mut tb) = (0.0, 0.0);
    for _ in 0..n {
        xa.extend(a.run(ta, h, 1));
        ta = xa.last().unwrap().0;
        xb.extend(b.run(tb, h, 1));
        tb = xb.last().unwrap().0;
    }
    assert_bitwise(&xa, &ra, "a, alternating");
    assert_bitwise(&xb, &rb, "b, alternating");
    drop((a, b));
    // In two threads at once.
    let (ya, yb) = std::thread::scope(|s| {
        let ja = s.spawn(|| solo(&sa, A, h, n));
        let jb = s.spawn(|| solo(&sb, 2.0 * A, h, n));
        (ja.join().unwrap(), jb.join().unwrap())
    });
    assert_bitwise(&ya, &ra, "a, threaded");
    assert_bitwise(&yb, &rb, "b, threaded");
    // One instance moved between threads (not concurrently) is fine too.
    let inst = instantiate("moved");
    inst.init(&sa);
    let (inst, first) = std::thread::spawn(move || {
        let r = inst.run(0.0, h, n / 2);
        (inst, r)
    })
    .join()
    .unwrap();
    let t = first.last().unwrap().0;
    let second = std::thread::spawn(move || inst.run(t, h, n - n / 2))
        .join()
        .unwrap();
    let mut moved = first;
    moved.extend(second);
    assert_bitwise(&moved, &ra, "moved across threads");
}

// ---------------------------------------------------------------------------
// 8. fmi2Reset
// ---------------------------------------------------------------------------

/// Goal: fmi2Reset returns to Instantiated with the start values, from
/// StepComplete, Terminated and Error, and a rerun matches the first run.
/// Setup: the small scene with a changed amplitude and courant number;
/// 100 steps of 50 ns; reset; reread the parameters in initialization mode.
/// Reference: the modelDescription start values; the first run.
/// Tolerance: bitwise.
#[test]
fn reset_restores_start_values() {
    let setup = Setup::small(5e-6).real(vr::SOLVER_COURANT, 0.25);
    let inst = instantiate("reset");
    inst.init(&setup);
    assert_eq!(inst.set_reals(&[vr::DRIVE_AMPLITUDE], &[3e-8]), fmi2OK);
    assert_eq!(inst.set_strings(&[vr::SCENE_FILE], &["x"]), fmi2Error);
    inst.clear_log();
    let first = inst.run(0.0, 5e-8, 100);
    for from in ["StepComplete", "Terminated", "Error"] {
        match from {
            "Terminated" => {
                inst.init(&setup);
                assert_eq!(inst.terminate(), fmi2OK);
            }
            "Error" => {
                inst.init(&setup);
                // A communication point far from the FMU's time: Error state.
                assert_eq!(inst.step(1.0, 1e-7), fmi2Error);
                inst.clear_log();
            }
            _ => {}
        }
        assert_eq!(inst.reset(), fmi2OK, "from {from}");
        assert_illegal(&inst, inst.get_reals(&OUTPUTS).0, "fmi2GetReal");
        assert_eq!(inst.setup_experiment(0.0, Some(5e-6)), fmi2OK);
        assert_eq!(inst.enter_init(), fmi2OK);
        let starts = [
            (vr::MESH_SPACING, 0.125e-3),
            (vr::SOLVER_COURANT, 0.6),
            (vr::PROBE_X3, 0.0),
            (vr::DRIVE_AMPLITUDE, 1e-8),
            (vr::MATERIAL_C11, 125.5e9),
        ];
        for (r, x) in starts {
            assert_eq!(inst.real(r), x, "vr {r} after reset from {from}");
        }
        assert_eq!(
            inst.get_booleans(&[vr::CRACK_ENABLED]),
            (fmi2OK, vec![fmi2True])
        );
        assert_eq!(inst.get_integers(&[vr::DRIVE_MODE]), (fmi2OK, vec![1]));
        assert_eq!(
            inst.get_strings(&[vr::SCENE_FILE]),
            (fmi2OK, vec![String::new()])
        );
        // The defaults' formulation 3 adds a twin for each particle of
        // the crack's row along the 2 mm crack (its upper face):
        // 2 mm / 0.125 mm + 1 = 17.
        assert_eq!(
            inst.get_integers(&[vr::MESH_PARTICLES]),
            (fmi2OK, vec![401 * 801 + 17])
        );
        // Rerun.
        inst.set_parameters(&setup);
        assert!(ok_or_warning(inst.exit_init()));
        assert_eq!(inst.set_reals(&[vr::DRIVE_AMPLITUDE], &[3e-8]), fmi2OK);
        let again = inst.run(0.0, 5e-8, 100);
        assert_bitwise(&again, &first, &format!("rerun after reset from {from}"));
        assert_eq!(inst.reset(), fmi2OK);
    }
}

// ---------------------------------------------------------------------------
// 9. fmi2GetFMUstate / fmi2SetFMUstate
// ---------------------------------------------------------------------------

/// Goal: a saved state brings the instance back exactly: the continuation
/// from it repeats bit for bit, also after fmi2Reset, after a failed step,
/// and into an existing state pointer.
/// Setup: the small scene; run to t1 = 2 us (40 steps of 50 ns), save,
/// run to t2 = 8 us recording, restore, run to t2 again.
/// Reference: the first continuation.
/// Tolerance: bitwise (outputs, time).
#[test]
fn fmu_state_round_trip() {
    let h = 5e-8;
    let inst = instantiate("state");
    inst.init(&Setup::small(1e-5));
    let before = inst.run(0.0, h, 40);
    let t1 = before.last().unwrap().0;
    let at_t1 = inst.outputs();
    let mut state: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(inst.get_state(&mut state), fmi2OK);
    assert!(!state.is_null());
    let first = inst.run(t1, h, 120);

    let check = |label: &str| {
        let (s, t) = inst.real_status(fmi2LastSuccessfulTime);
        assert_eq!((s, t.to_bits()), (fmi2OK, t1.to_bits()), "{label}");
        let o = inst.outputs();
        for j in 0..7 {
            assert_eq!(
                o[j].to_bits(),
                at_t1[j].to_bits(),
                "{label}: {}",
                OUTPUT_NAMES[j]
            );
        }
        let again = inst.run(t1, h, 120);
        assert_bitwise(&again, &first, label);
    };
    assert_eq!(inst.set_state(state), fmi2OK);
    check("restored");
    // Again from the same state (it is not consumed).
    assert_eq!(inst.set_state(state), fmi2OK);
    check("restored twice");
    // After fmi2Reset (Instantiated, no simulation built).
    assert_eq!(inst.reset(), fmi2OK);
    assert_eq!(inst.set_state(state), fmi2OK, "{:?}", inst.records());
    check("restored after reset");
    // Out of the Error state after a refused step.
    assert_eq!(inst.step(0.0, h), fmi2Error);
    inst.clear_log();
    assert_eq!(inst.set_state(state), fmi2OK);
    check("restored after an error");
    // Into an existing state: fmi2GetFMUstate overwrites it.
    let mut other: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(inst.get_state(&mut other), fmi2OK);
    assert_eq!(inst.set_state(state), fmi2OK);
    let kept = other;
    assert_eq!(inst.get_state(&mut other), fmi2OK);
    assert_eq!(other, kept, "the existing state is reused");
    assert_eq!(inst.run(t1, h, 10).len(), 10);
    assert_eq!(inst.set_state(other), fmi2OK);
    check("restored from an overwritten state");
    // A state saved in initialization mode returns there.
    let init = instantiate("init-state");
    assert_eq!(init.setup_experiment(0.0, Some(1e-5)), fmi2OK);
    assert_eq!(init.enter_init(), fmi2OK);
    init.set_parameters(&Setup::small(1e-5));
    let mut in_init: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(init.get_state(&mut in_init), fmi2OK);
    assert!(ok_or_warning(init.exit_init()));
    assert_eq!(init.run(0.0, h, 5).len(), 5);
    assert_eq!(init.set_state(in_init), fmi2OK);
    assert_illegal(&init, init.step(5.0 * h, h), "fmi2DoStep");
    assert!(ok_or_warning(init.exit_init()));
    assert_bitwise(
        &init.run(0.0, h, 40),
        &before,
        "from a state saved in initialization mode",
    );

    for mut s in [state, other, in_init] {
        assert_eq!(inst.free_state(&mut s), fmi2OK);
        assert!(s.is_null());
    }
    // Freeing NULL is fine.
    let mut none: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(inst.free_state(&mut none), fmi2OK);
}

// ---------------------------------------------------------------------------
// 10. Serialized FMU states
// ---------------------------------------------------------------------------

/// Goal: a serialized state restores in a new instance after the original
/// is freed, bit for bit; damaged blobs are refused (fmi2Error, logged)
/// and leave the instance usable.
/// Setup: the small scene, run to 2 us, save and serialize, run to 8 us
/// recording, free; a new instance deserializes and continues. Damaged
/// blobs: truncated, one byte flipped, one byte added, empty, a frame of
/// another GUID, a valid frame whose payload lacks particle data or holds a
/// NaN.
/// Reference: the original continuation.
/// Tolerance: bitwise.
#[test]
fn serialized_state_in_a_new_instance() {
    let h = 5e-8;
    let mut a = instantiate("orig");
    a.init(&Setup::small(1e-5));
    let t1 = a.run(0.0, h, 40).last().unwrap().0;
    let mut state: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(a.get_state(&mut state), fmi2OK);
    let (s, blob) = a.serialize(state);
    assert_eq!(s, fmi2OK);
    assert!(blob.len() > 32 * PARTICLES as usize, "{} bytes", blob.len());
    // Serializing twice gives the same bytes.
    assert_eq!(a.serialize(state).1, blob);
    let first = a.run(t1, h, 120);
    // Its blob outlives the instance (the state itself is freed with it).
    a.free();

    let b = instantiate("copy");
    let mut restored: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(
        b.deserialize(&blob, &mut restored),
        fmi2OK,
        "{:?}",
        b.records()
    );
    assert_eq!(b.set_state(restored), fmi2OK, "{:?}", b.records());
    assert_eq!(b.real(vr::MESH_SPACING), SPACING);
    assert_eq!(
        b.real_status(fmi2LastSuccessfulTime).1.to_bits(),
        t1.to_bits()
    );
    assert_bitwise(&b.run(t1, h, 120), &first, "deserialized in a new instance");
    // The unserialized state was freed with its instance: refused, never
    // read (only its blob outlives the instance) — unless the allocator
    // gave its address to the state just deserialized, which is then a
    // live state like any other.
    if state != restored {
        assert_eq!(b.set_state(state), fmi2Error);
    }
    // Re-serializing the restored state gives the original blob.
    assert_eq!(b.serialize(restored).1, blob);

    // Damaged blobs.
    let mut damaged: Vec<(&str, Vec<u8>)> = vec![
        ("truncated", blob[..blob.len() - 1].to_vec()),
        ("half", blob[..blob.len() / 2].to_vec()),
        ("empty", Vec::new()),
        ("one byte added", [blob.as_slice(), &[0]].concat()),
    ];
    for at in [3, 13, 20, 40, blob.len() / 2, blob.len() - 3] {
        let mut x = blob.clone();
        x[at] ^= 0x10;
        damaged.push(("flipped byte", x));
    }
    let parts = fmi_export::serial::unframe(guid(), &blob).unwrap();
    let (sc, pc, payload) = (parts.state_code, parts.phase_code, parts.payload.to_vec());
    damaged.push((
        "another GUID",
        fmi_export::serial::frame("{other}", sc, pc, &payload),
    ));
    let payload_damage: Vec<(&str, Vec<u8>, &str)> = vec![
        (
            "payload without its last value",
            payload[..payload.len() - 8].to_vec(),
            "bytes of particle data",
        ),
        (
            "payload with a NaN",
            {
                let mut p = payload.clone();
                let n = p.len();
                p[n - 8..].copy_from_slice(&f64::NAN.to_le_bytes());
                p
            },
            "non-finite",
        ),
        (
            "payload without its header",
            payload[..4].to_vec(),
            "shorter than its length",
        ),
    ];
    for (what, bytes) in &damaged {
        let mut st = restored;
        let s = b.deserialize(bytes, &mut st);
        assert_error_logged(&b, s, &["fmi2DeSerializeFMUstate"]);
        assert_eq!(st, restored, "{what}: the state pointer is untouched");
    }
    for (what, p, needle) in &payload_damage {
        let framed = fmi_export::serial::frame(guid(), sc, pc, p);
        let mut st: fmi2FMUstate = std::ptr::null_mut();
        let s = b.deserialize(&framed, &mut st);
        assert!(st.is_null(), "{what}");
        assert_error_logged(&b, s, &["fmi2DeSerializeFMUstate", needle]);
    }
    // A wrong size for fmi2SerializeFMUstate is refused too.
    let mut buf = vec![0u8; blob.len() - 1];
    // SAFETY: buf holds the stated number of bytes.
    let s = unsafe {
        (fmu().serialize_fmu_state)(b.c, restored, buf.as_mut_ptr() as *mut fmi2Byte, buf.len())
    };
    assert_error_logged(&b, s, &["fmi2SerializeFMUstate", "not the serialized size"]);
    // The instance is unharmed and the good blob still restores.
    assert_eq!(b.set_state(restored), fmi2OK);
    assert_bitwise(&b.run(t1, h, 120), &first, "after refused blobs");
    assert_eq!(b.free_state(&mut restored), fmi2OK);
    // The original instance's state went with it (and `restored`, even if
    // it had the same address, is freed now).
    assert_eq!(b.free_state(&mut state), fmi2Error);
}

// ---------------------------------------------------------------------------
// 11. Communication step size
// ---------------------------------------------------------------------------

/// Linear interpolation of a run at time `t` between its points.
fn interpolate(run: &[(f64, Outputs)], t: f64) -> Outputs {
    let k = run.partition_point(|(tk, _)| *tk < t);
    assert!(k > 0 && k < run.len(), "t = {t:e} outside the reference");
    let ((t0, o0), (t1, o1)) = (run[k - 1], run[k]);
    let a = (t - t0) / (t1 - t0);
    std::array::from_fn(|j| o0[j] + (o1[j] - o0[j]) * a)
}

/// Goal: the outputs do not depend on the communication step size: the
/// internal grid is fixed (dt) and the outputs at a communication point t
/// are the linear interpolation between the grid points around t, so at any
/// t they are one fixed function of t.
/// Setup: the small scene (burst drive), to 10 us; a reference run with
/// h = dt (every grid point); runs with h = 1 us, 0.5 us, 0.25 us, 0.37 us,
/// 10 dt and 2.5 dt.
/// Reference: the h = dt run, interpolated linearly at each run's
/// communication points.
/// Tolerance: 1e-12 of each output's largest magnitude in the reference
/// (round-off of the interpolation weights).
#[test]
fn outputs_do_not_depend_on_the_step_size() {
    let setup = Setup::small(1.1e-5);
    let inst = instantiate("ref");
    inst.init(&setup);
    let dt = inst.real(vr::SOLVER_TIME_STEP);
    let mut reference = vec![(0.0, inst.outputs())];
    reference.extend(inst.run(0.0, dt, (1e-5 / dt).ceil() as usize + 1));
    let scale: Vec<f64> = (0..7)
        .map(|j| {
            reference
                .iter()
                .map(|(_, o)| o[j].abs())
                .fold(0.0, f64::max)
        })
        .collect();
    assert!(scale[1] > 0.05 * A && scale[6] > 0.9 * A, "{scale:?}");
    for h in [1e-6, 0.5e-6, 0.25e-6, 0.37e-6, 10.0 * dt, 2.5 * dt] {
        let inst = instantiate("h");
        inst.init(&setup);
        let n = (1e-5 / h + 1e-9).floor() as usize;
        for (t, o) in inst.run(0.0, h, n) {
            let r = interpolate(&reference, t);
            for j in 0..7 {
                assert!(
                    (o[j] - r[j]).abs() <= 1e-12 * scale[j],
                    "h = {h:e}, t = {t:e}: {} = {:e}, reference {:e}",
                    OUTPUT_NAMES[j],
                    o[j],
                    r[j]
                );
            }
        }
    }
}

/// Goal: fmi2DoStep checks its communication point against the FMU's time
/// (within 1e-3 dt), the stop time and the particle updates of one call;
/// each refusal is an fmi2Error that leaves the instance as it was.
/// Setup: the small scene, stop 1 us; another without a stop time.
/// Reference: the model's TIME_TOLERANCE = 1e-3 of the internal step and
/// MAX_UPDATES_PER_DO_STEP = 1e11; after the refusals the outputs equal a
/// straight run's, bit for bit.
/// Tolerance: exact statuses and bits.
#[test]
fn communication_point_must_match_the_fmu_time() {
    let inst = instantiate("time");
    inst.init(&Setup::small(1e-6));
    let dt = inst.real(vr::SOLVER_TIME_STEP);
    let h = 1e-7;
    // Within 1e-3 dt: accepted; the FMU keeps its own time.
    assert_eq!(inst.step(0.5e-3 * dt, h), fmi2OK);
    assert_eq!(inst.step(h - 0.5e-3 * dt, h), fmi2OK);
    assert_eq!(inst.real_status(fmi2LastSuccessfulTime).1, h + h);
    // Passing the stop time is refused; the refusal changes nothing, and
    // the instance steps on (fmi2Error without the Error state).
    let s = inst.step(2.0 * h, 1e-6);
    // The layer names the function once.
    assert!(
        inst.logged(&["fmi2DoStep: the step to"]),
        "{:?}",
        inst.records()
    );
    assert!(
        !inst.logged(&["fmi2DoStep: fmi2DoStep"]),
        "{:?}",
        inst.records()
    );
    assert_error_logged(&inst, s, &["passes stopTime"]);
    assert_eq!(inst.step(2.0 * h, h), fmi2OK, "{:?}", inst.records());
    // More than 1e-3 dt off: refused, likewise.
    let s = inst.step(3.0 * h + 2e-3 * dt, h);
    assert_error_logged(
        &inst,
        s,
        &["currentCommunicationPoint", "differs from the FMU time"],
    );
    let s = inst.step(3.0 * h - 2e-3 * dt, h);
    assert_error_logged(&inst, s, &["differs from the FMU time"]);
    // After every refusal the run goes on exactly as one never refused.
    assert_eq!(inst.step(3.0 * h, h), fmi2OK, "{:?}", inst.records());
    assert_eq!(inst.real_status(fmi2LastSuccessfulTime).1, 4.0 * h);
    let refused = inst.outputs();
    let straight = instantiate("time2");
    straight.init(&Setup::small(1e-6));
    let run = straight.run(0.0, h, 4);
    assert_eq!(
        refused.map(f64::to_bits),
        run.last().unwrap().1.map(f64::to_bits)
    );
    // Without a stop time: a step of more particle updates than one call
    // may take (1e11) is refused, naming the step size that would fit, and
    // the instance steps on.
    let open = instantiate("time3");
    assert_eq!(open.setup_experiment(0.0, None), fmi2OK);
    assert_eq!(open.enter_init(), fmi2OK);
    open.set_parameters(&Setup::small(1e-6));
    assert_eq!(open.exit_init(), fmi2OK);
    let s = open.step(0.0, 1e3);
    assert_error_logged(&open, s, &["particle updates", "at most"]);
    assert_eq!(open.step(0.0, h), fmi2OK, "{:?}", open.records());
}

// ---------------------------------------------------------------------------
// 12. Direct drive
// ---------------------------------------------------------------------------

/// Goal: in direct mode (drive.mode = 2) the input drive.amplitude is the
/// top-face displacement: without input derivatives drive.u3 holds the
/// input; with first derivatives the drive follows the line value + slope
/// (t - t_i) over the step and drive.u3 at the communication point is its
/// end value; order 2 is refused.
/// Setup: the small scene, drive.mode = 2, an importer's sine u(t) = A
/// sin(2 pi f t) sampled at communication points h = 10 dt (grid points).
/// Reference: u(t_i) (held) and u(t_i) + u'(t_i) h (first order); the sine
/// itself within the extrapolation error.
/// Tolerance: held value bitwise; the line's end value to 1e-12 A; the sine
/// to A (2 pi f h)^2 / 2 = 2.3 % of A.
#[test]
fn direct_drive_follows_the_input() {
    let setup = Setup::small(2e-5).integer(vr::DRIVE_MODE, 2);
    let w = 2.0 * PI * F;
    let u = |t: f64| A * (w * t).sin();
    let du = |t: f64| A * w * (w * t).cos();
    for with_derivative in [false, true] {
        let inst = instantiate("direct");
        inst.init(&setup);
        let dt = inst.real(vr::SOLVER_TIME_STEP);
        let h = 10.0 * dt;
        let mut t = 0.0;
        for i in 0..20 {
            assert_eq!(inst.set_reals(&[vr::DRIVE_AMPLITUDE], &[u(t)]), fmi2OK);
            if with_derivative {
                let s = inst.set_input_derivatives(&[vr::DRIVE_AMPLITUDE], &[1], &[du(t)]);
                assert_eq!(s, fmi2OK, "{:?}", inst.records());
            }
            assert_eq!(inst.step(t, h), fmi2OK, "{:?}", inst.records());
            let got = inst.real(vr::DRIVE_U3);
            if with_derivative {
                let line = u(t) + du(t) * h;
                assert!(
                    (got - line).abs() <= 1e-12 * A,
                    "step {i}: {got:e} vs {line:e}"
                );
                let err = A * (w * h).powi(2) / 2.0;
                assert!((got - u(t + h)).abs() <= err, "step {i}: {got:e} vs sine");
            } else {
                assert_eq!(got.to_bits(), u(t).to_bits(), "step {i}: held input");
            }
            assert_finite(&inst.outputs(), t);
            t += h;
        }
        // The wave reaches probe A.
        assert!(inst.real(vr::PROBE_U3).abs() > 0.0);
        // Order 2 is refused; the instance goes on.
        let s = inst.set_input_derivatives(&[vr::DRIVE_AMPLITUDE], &[2], &[0.0]);
        assert_error_logged(&inst, s, &["order 2", "only order 1"]);
        let s = inst.set_input_derivatives(&[vr::PROBE_U3], &[1], &[0.0]);
        assert_error_logged(&inst, s, &["not an input"]);
        assert_eq!(inst.step(t, h), fmi2OK);
    }
}

/// Goal: with communication points between grid points, the direct drive's
/// output at a communication point lies on the input's line: the grid point
/// just past the communication point continues the line, so the linear
/// interpolation between the grid points around it is exact.
/// Setup: as direct_drive_follows_the_input with h = 0.37 us (10.9 dt).
/// Reference: u(t_i) + u'(t_i) h.
/// Tolerance: round-off, 1e-12 A.
#[test]
fn direct_drive_between_grid_points() {
    let setup = Setup::small(1e-5).integer(vr::DRIVE_MODE, 2);
    let w = 2.0 * PI * F;
    let u = |t: f64| A * (w * t).sin();
    let du = |t: f64| A * w * (w * t).cos();
    let inst = instantiate("direct");
    inst.init(&setup);
    let dt = inst.real(vr::SOLVER_TIME_STEP);
    let h = 0.37e-6;
    let mut t = 0.0;
    for i in 0..20 {
        assert_eq!(inst.set_reals(&[vr::DRIVE_AMPLITUDE], &[u(t)]), fmi2OK);
        let s = inst.set_input_derivatives(&[vr::DRIVE_AMPLITUDE], &[1], &[du(t)]);
        assert_eq!(s, fmi2OK);
        assert_eq!(inst.step(t, h), fmi2OK);
        let got = inst.real(vr::DRIVE_U3);
        let line = u(t) + du(t) * h;
        assert!(
            (got - line).abs() <= 1e-12 * A,
            "step {i}: {got:e} vs {line:e} (dt = {dt:e})"
        );
        t += h;
    }
}

/// Goal: in direct drive the FMU outputs the face velocity it gave
/// (drive.velocity) and the plate's reaction on the face (drive.force,
/// positive outwards), which takes energy from the face at the rate of the
/// plane wave's radiation load.
/// Setup: the small scene in direct mode, a 0.2 MHz sine of amplitude A
/// with its derivative, a communication step of one internal step dt, 60
/// steps (4 us: the wave has not reached the crack or the sides).
/// Reference: drive.velocity = the face's move in the step over dt (from
/// the last line's end to this one's, u(t_i) + u'(t_i) dt); the
/// work the face does on the plate, -sum F v h, against the plane-wave
/// load's, sum rho c_P v^2 W h (W = drive.width; the engine test checks the
/// load to 2e-4 on a 1D strip; here the aperture's edges, the lattice's
/// dispersion and the reaction's lag of one internal step count).
/// Tolerance: velocity 1e-9 of A w; the work within 15 % (measured ratio
/// 0.914).
#[test]
fn direct_drive_outputs_the_face_velocity_and_the_reaction() {
    let setup = Setup::small(2e-5).integer(vr::DRIVE_MODE, 2);
    // 0.2 MHz: 15 particles a wavelength at this spacing (at 1 MHz the
    // lattice barely carries the wave and the load is mostly reactive).
    let w = 2.0 * PI * 0.2e6;
    let u = |t: f64| A * (w * t).sin();
    let du = |t: f64| A * w * (w * t).cos();
    let inst = instantiate("direct");
    inst.init(&setup);
    let h = inst.real(vr::SOLVER_TIME_STEP);
    let (rho, c33, width) = (
        inst.real(vr::MATERIAL_DENSITY),
        inst.real(vr::MATERIAL_C33),
        inst.real(vr::DRIVE_WIDTH),
    );
    let mut t = 0.0;
    let (mut work, mut plane, mut last) = (0.0, 0.0, 0.0);
    for i in 0..60 {
        assert_eq!(inst.set_reals(&[vr::DRIVE_AMPLITUDE], &[u(t)]), fmi2OK);
        let s = inst.set_input_derivatives(&[vr::DRIVE_AMPLITUDE], &[1], &[du(t)]);
        assert_eq!(s, fmi2OK);
        assert_eq!(inst.step(t, h), fmi2OK);
        let v = inst.real(vr::DRIVE_VELOCITY);
        // The face moved from the last line's end to this one's.
        let end = u(t) + du(t) * h;
        let want = (end - last) / h;
        last = end;
        assert!(
            (v - want).abs() <= 1e-9 * A * w,
            "step {i}: {v:e} vs {want:e}"
        );
        work -= inst.real(vr::DRIVE_FORCE) * v * h;
        plane += rho * (c33 / rho).sqrt() * v * v * width * h;
        t += h;
    }
    let ratio = work / plane;
    println!("direct drive: the face's work {work:.4e} J/m, the plane-wave load's {plane:.4e} J/m, ratio {ratio:.4}");
    assert!((ratio - 1.0).abs() < 0.15, "{ratio}");
}

// ---------------------------------------------------------------------------
// 14. fmi2GetRealStatus
// ---------------------------------------------------------------------------

/// Goal: fmi2GetRealStatus(fmi2LastSuccessfulTime) answers the time
/// reached: the start time after exitInit, the end of each step, the same
/// after fmi2Terminate; a refused step does not advance it.
/// Setup: the small scene with startTime = 1 us; steps of 0.1 us.
/// Reference: the importer's own sum of the step sizes.
/// Tolerance: bitwise (the FMU adds h to its time as the importer does).
#[test]
fn last_successful_time() {
    let inst = instantiate("status");
    assert_eq!(inst.setup_experiment(1e-6, Some(3e-6)), fmi2OK);
    assert_eq!(inst.enter_init(), fmi2OK);
    inst.set_parameters(&Setup::small(3e-6));
    assert!(ok_or_warning(inst.exit_init()));
    assert_eq!(inst.real_status(fmi2LastSuccessfulTime), (fmi2OK, 1e-6));
    let mut t = 1e-6;
    for _ in 0..10 {
        assert_eq!(inst.step(t, 1e-7), fmi2OK);
        t += 1e-7;
        let (s, got) = inst.real_status(fmi2LastSuccessfulTime);
        assert_eq!((s, got.to_bits()), (fmi2OK, t.to_bits()));
    }
    // The burst starts at startTime: the run equals one from 0, shifted.
    let shifted = inst.outputs();
    let zero = instantiate("zero");
    zero.init(&Setup::small(3e-6));
    let from_zero = zero.run(0.0, 1e-7, 10).last().unwrap().1;
    for j in 0..7 {
        let tol = 1e-9 * from_zero[j].abs().max(1e-30);
        assert!(
            (shifted[j] - from_zero[j]).abs() <= tol,
            "{}",
            OUTPUT_NAMES[j]
        );
    }
    // A refused step leaves the time where it was.
    let s = inst.step(t, 1e-5);
    assert_error_logged(&inst, s, &["passes stopTime"]);
    assert_eq!(inst.real_status(fmi2LastSuccessfulTime), (fmi2OK, t));
    assert_eq!(inst.reset(), fmi2OK);
    inst.init(&Setup::small(3e-6));
    assert_eq!(inst.step(0.0, 1e-7), fmi2OK);
    assert_eq!(inst.terminate(), fmi2OK);
    assert_eq!(inst.real_status(fmi2LastSuccessfulTime), (fmi2OK, 1e-7));
}

// ---------------------------------------------------------------------------
// 15. A drive beyond the model's range is refused, never run into NaN
// ---------------------------------------------------------------------------

/// Goal: an input that would leave the model's validity (a drive amplitude
/// beyond 0.05 l0) is refused
/// when set, with the allowed range; the instance goes on with the last good
/// input and finite outputs. (The blow-up guard itself is tested on the
/// engine through a test-only path: no valid parameter set reaches it.)
/// Setup: the small scene (l0 = 1 mm); drive.amplitude set to 1 mm after 10
/// good steps.
/// Reference: the range 0.05 l0 = 5e-5 m. Tolerance: exact statuses; the
/// continuation equals a run that never saw the refused value.
#[test]
fn out_of_range_drive_is_refused() {
    let inst = instantiate("bigdrive");
    inst.init(&Setup::small(1e-5));
    let good = inst.run(0.0, 1e-7, 10);
    let (t, _) = *good.last().unwrap();
    let s = inst.set_reals(&[vr::DRIVE_AMPLITUDE], &[1e-3]);
    assert_error_logged(&inst, s, &["drive.amplitude", "small-strain", "5e-5"]);
    let after = inst.run(t, 1e-7, 5);
    let reference = instantiate("reference");
    reference.init(&Setup::small(1e-5));
    let all = reference.run(0.0, 1e-7, 15);
    for (a, b) in after.iter().zip(&all[10..]) {
        assert_finite(&a.1, a.0);
        assert_eq!(a.1.map(f64::to_bits), b.1.map(f64::to_bits));
    }
}

// ---------------------------------------------------------------------------
// 16. Scene file from the resources
// ---------------------------------------------------------------------------

/// Goal: scene.file is read relative to fmuResourceLocation, explicitly set
/// parameters override it, and an unreadable file fails exitInit naming
/// scene.file.
/// Setup: a TOML scene (l0 = 1 mm, probe x3 = 90 mm) in a temporary
/// resources directory; probe.x3 set explicitly to 80 mm.
/// Reference: the file's and the explicit values.
/// Tolerance: exact.
#[test]
fn scene_file_from_resources() {
    let dir = std::env::temp_dir().join(format!("mpscrack-fmu-tests-{}", std::process::id()));
    let res = dir.join("resources");
    std::fs::create_dir_all(&res).unwrap();
    std::fs::write(
        res.join("scene.toml"),
        "[mesh]\nspacing = 0.001\n\n[probe]\nx1 = 0.02\nx3 = 0.09\n",
    )
    .unwrap();
    let location = format!("file://{}", res.display());
    let open = |file: &str, location: Option<&str>| {
        let inst = instantiate_with(InstantiateArgs {
            name: Some("file"),
            resources: location,
            ..Default::default()
        });
        assert!(!inst.c.is_null());
        assert_eq!(inst.setup_experiment(0.0, Some(1e-6)), fmi2OK);
        assert_eq!(inst.enter_init(), fmi2OK);
        assert_eq!(inst.set_strings(&[vr::SCENE_FILE], &[file]), fmi2OK);
        assert_eq!(inst.set_reals(&[vr::PROBE_X3], &[0.08]), fmi2OK);
        // The paper's method: the lattice of 51 x 101 particles, no twins.
        assert_eq!(inst.set_integers(&[vr::SOLVER_FORMULATION], &[1]), fmi2OK);
        inst
    };
    let inst = open("scene.toml", Some(&location));
    assert!(ok_or_warning(inst.exit_init()), "{:?}", inst.records());
    assert_eq!(
        inst.get_integers(&[vr::MESH_PARTICLES]),
        (fmi2OK, vec![PARTICLES])
    );
    assert_eq!(inst.real(vr::MESH_SPACING), 1e-3);
    assert_eq!(inst.real(vr::PROBE_X1), 0.02);
    assert_eq!(inst.real(vr::PROBE_X3), 0.08);
    assert_eq!(
        inst.get_strings(&[vr::SCENE_FILE]),
        (fmi2OK, vec!["scene.toml".into()])
    );
    assert_eq!(inst.step(0.0, 1e-7), fmi2OK);
    // An absolute path works without resources.
    let abs = res.join("scene.toml").display().to_string();
    let inst = open(&abs, None);
    assert!(ok_or_warning(inst.exit_init()), "{:?}", inst.records());
    assert_eq!(
        inst.get_integers(&[vr::MESH_PARTICLES]),
        (fmi2OK, vec![PARTICLES])
    );
    // Missing file; relative file without resources.
    let inst = open("missing.toml", Some(&location));
    let s = inst.exit_init();
    assert_error_logged(&inst, s, &["'scene.file'"]);
    let inst = open("scene.toml", None);
    let s = inst.exit_init();
    assert_error_logged(&inst, s, &["'scene.file'", "no fmuResourceLocation"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Goal: the crack-face parameters beyond the paper reach the engine
/// through the FMU, and friction's slip state survives a serialized state.
/// Setup: the small scene with crack.friction = 0.5 and
/// crack.closurePressure = 20 kPa (of the order of the wave's stress at 10
/// nm); 600 steps of 50 ns; the state serialized after 200 and restored in
/// a new instance.
/// Reference: frictionless, crack.frictionEnergy stays exactly 0; with
/// friction it grows (never decreases); the restored run equals the
/// original bit for bit, the dissipated energy included.
/// Tolerance: exact.
#[test]
fn friction_energy_and_its_state_through_the_fmu() {
    let h = 5e-8;
    let energy = |inst: &Inst, t0: f64, n: usize| -> Vec<f64> {
        let mut t = t0;
        (0..n)
            .map(|_| {
                assert_eq!(inst.step(t, h), fmi2OK, "{:?}", inst.records());
                t += h;
                inst.real(vr::CRACK_FRICTION_ENERGY)
            })
            .collect()
    };
    let plain = instantiate("frictionless");
    plain.init(&Setup::small(4e-5));
    assert!(energy(&plain, 0.0, 600).iter().all(|&e| e == 0.0));

    let setup = Setup::small(4e-5)
        .real(vr::CRACK_FRICTION, 0.5)
        .real(vr::CRACK_CLOSURE_PRESSURE, 2e4);
    let a = instantiate("friction");
    a.init(&setup);
    let head = energy(&a, 0.0, 200);
    let mut state: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(a.get_state(&mut state), fmi2OK);
    let (s, blob) = a.serialize(state);
    assert_eq!(s, fmi2OK);
    let tail = energy(&a, 200.0 * h, 400);
    let all: Vec<f64> = head.iter().chain(&tail).copied().collect();
    assert!(all.windows(2).all(|w| w[1] >= w[0]), "never decreases");
    let last = *all.last().unwrap();
    println!("dissipated by friction: {last:.3e} J/m");
    assert!(last > 0.0);

    let b = instantiate("restored");
    let mut restored: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(
        b.deserialize(&blob, &mut restored),
        fmi2OK,
        "{:?}",
        b.records()
    );
    assert_eq!(b.set_state(restored), fmi2OK, "{:?}", b.records());
    let again = energy(&b, 200.0 * h, 400);
    assert_eq!(
        again.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
        tail.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
    );
}

/// Goal: mesh.spacing = 0 through the FMU: the spacing is chosen from the
/// measured dispersion, the calculated parameters know it before exitInit,
/// and the choice is logged.
/// Setup: the small scene with mesh.spacing = 0, mesh.harmonics = 1,
/// mesh.accuracy = 0.2 (a coarse lattice, so the test is fast); logging on.
/// Reference: the engine's own choice (verify::auto_spacing).
/// Tolerance: exact particle counts.
#[test]
fn automatic_spacing_through_the_fmu() {
    let setup = Setup::small(1e-6)
        .real(vr::MESH_SPACING, 0.0)
        .real(vr::MESH_ACCURACY, 0.2)
        .integer(vr::MESH_HARMONICS, 1);
    let mut scene = mpscrack::engine::Scene::paper();
    scene.mesh.spacing = 0.0;
    scene.mesh.accuracy = 0.2;
    scene.mesh.harmonics = 1;
    scene.probe.x3 = 0.09;
    let auto = mpscrack::engine::verify::auto_spacing(&scene).unwrap();
    let sim = mpscrack::engine::Simulation::new(&scene, 0.0).unwrap();
    let want = sim.particles() as i32;

    let inst = instantiate_with(InstantiateArgs {
        logging_on: true,
        ..Default::default()
    });
    assert_eq!(inst.setup_experiment(0.0, Some(setup.stop)), fmi2OK);
    assert_eq!(inst.enter_init(), fmi2OK);
    inst.set_parameters(&setup);
    assert_eq!(
        inst.get_integers(&[vr::MESH_PARTICLES]),
        (fmi2OK, vec![want])
    );
    let s = inst.exit_init();
    assert!(ok_or_warning(s), "{:?}", inst.records());
    assert_eq!(
        inst.get_integers(&[vr::MESH_PARTICLES]),
        (fmi2OK, vec![want])
    );
    assert!(
        inst.logged(&["mesh.spacing = 0 (automatic)", &format!("{:.4e}", auto.l0)]),
        "{:?}",
        inst.records()
    );
    println!("{}", auto.note);
}

/// Goal: `solver.flushSubnormals` through the FMU: accepted as a Boolean
/// parameter, read back, and changing the outputs only by amounts far
/// below any displacement of interest.
/// Setup: the small scene, 300 communication steps of 50 ns, with the
/// parameter false (the default) and true.
/// Reference: the run with the parameter false. Tolerance: every output
/// within 1e-250 (flushing touches values below 1.0e-289 only; the drive
/// moves the probes by about 1e-9 m).
#[test]
fn flush_subnormals_through_the_fmu() {
    let off = solo(&Setup::small(1.5e-5), 1e-8, 5e-8, 300);
    let inst = instantiate("flushing");
    inst.init(&Setup::small(1.5e-5).boolean(vr::SOLVER_FLUSH_SUBNORMALS, true));
    assert_eq!(
        inst.get_booleans(&[vr::SOLVER_FLUSH_SUBNORMALS]),
        (fmi2OK, vec![fmi2True])
    );
    assert_eq!(inst.set_reals(&[vr::DRIVE_AMPLITUDE], &[1e-8]), fmi2OK);
    let on = inst.run(0.0, 5e-8, 300);
    let worst = off
        .iter()
        .zip(&on)
        .flat_map(|((_, a), (_, b))| a.iter().zip(b).map(|(x, y)| (x - y).abs()))
        .fold(0.0f64, f64::max);
    let peak = off.iter().map(|(_, o)| o[1].abs()).fold(0.0f64, f64::max);
    println!("largest output difference {worst:e} (probe A peak {peak:e} m)");
    assert!(peak > 1e-10, "the wave reached probe A");
    assert!(worst < 1e-250, "{worst:e}");
}

/// Goal: `solver.singlePrecision` through the FMU: accepted as a Boolean
/// parameter, read back, the outputs those of double precision to f32
/// round-off; with formulation 2 (no single-precision sweep) run in
/// double precision with a logged note naming the parameter; the scene
/// log says which precision runs.
/// Setup: the small scene, 300 communication steps of 50 ns, the
/// parameter false (the default) and true.
/// Reference: the run with the parameter false. Tolerance: the probe
/// outputs within 1e-4 of probe A's peak (f32's unit round-off is 6e-8;
/// tests/engine_single.rs measures 2.5e-6).
#[test]
fn single_precision_through_the_fmu() {
    let off = solo(&Setup::small(1.5e-5), 1e-8, 5e-8, 300);
    let inst = instantiate("single");
    assert_eq!(inst.set_debug_logging(true, &["logScene"]), fmi2OK);
    inst.init(&Setup::small(1.5e-5).boolean(vr::SOLVER_SINGLE_PRECISION, true));
    assert_eq!(
        inst.get_booleans(&[vr::SOLVER_SINGLE_PRECISION]),
        (fmi2OK, vec![fmi2True])
    );
    assert!(
        inst.logged(&["state in single precision"]),
        "{:?}",
        inst.records()
    );
    assert_eq!(inst.set_reals(&[vr::DRIVE_AMPLITUDE], &[1e-8]), fmi2OK);
    let on = inst.run(0.0, 5e-8, 300);
    let peak = off.iter().map(|(_, o)| o[1].abs()).fold(0.0f64, f64::max);
    let worst = off
        .iter()
        .zip(&on)
        .flat_map(|((_, a), (_, b))| a[..4].iter().zip(&b[..4]).map(|(x, y)| (x - y).abs()))
        .fold(0.0f64, f64::max);
    println!(
        "largest probe difference {:.2e} of probe A's peak {peak:e} m",
        worst / peak
    );
    assert!(peak > 1e-10, "the wave reached probe A");
    assert!(worst < 1e-4 * peak, "{worst:e}");
    // Where no single-precision sweep applies, the run is in double
    // precision and the log says so (single precision is the default, so
    // every formulation must still initialise).
    let f2 = instantiate("single-f2");
    assert_eq!(f2.set_debug_logging(true, &["logScene"]), fmi2OK);
    assert_eq!(f2.setup_experiment(0.0, Some(1.5e-5)), fmi2OK);
    assert_eq!(f2.enter_init(), fmi2OK);
    let setup = Setup::small(1.5e-5)
        .boolean(vr::SOLVER_SINGLE_PRECISION, true)
        .integer(vr::SOLVER_FORMULATION, 2);
    f2.set_parameters(&setup);
    assert_eq!(f2.exit_init(), fmi2OK);
    assert!(
        f2.logged(&[
            "solver.singlePrecision",
            "formulation 2",
            "double precision"
        ]),
        "{:?}",
        f2.records()
    );
    assert!(
        f2.logged(&["state in double precision"]),
        "{:?}",
        f2.records()
    );
    assert_eq!(f2.step(0.0, 5e-8), fmi2OK);
}
