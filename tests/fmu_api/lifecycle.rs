//! The life cycle: instantiation and its arguments, the call sequence,
//! independent instances, fmi2Reset.

use super::*;
use std::f64::consts::PI;
use std::ffi::CStr;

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
        ..args()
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
        ..args()
    });
    assert!(inst.c.is_null());
    assert!(inst.logged_error(&["fmi2ModelExchange is not supported"]));

    let inst = instantiate_with(InstantiateArgs {
        fmu_type: 7,
        ..args()
    });
    assert!(inst.c.is_null());
    assert!(inst.logged_error(&["unknown fmuType 7"]));

    for name in [None, Some("")] {
        let inst = instantiate_with(InstantiateArgs { name, ..args() });
        assert!(inst.c.is_null());
        assert!(inst.logged_error(&["instanceName is NULL or empty"]));
    }

    let inst = instantiate_with(InstantiateArgs {
        guid: None,
        ..args()
    });
    assert!(inst.c.is_null());
    assert!(inst.logged_error(&["fmuGUID is NULL"]));

    // NULL callbacks: nowhere to log to; NULL.
    // SAFETY: the callbacks pointer is NULL on purpose.
    let c = unsafe { instantiate_raw("nocb", std::ptr::null()) };
    assert!(c.is_null());

    // A NULL logger inside the callbacks is fine: nothing is logged, errors
    // are still reported by status.
    let inst = instantiate_with(InstantiateArgs {
        logger: false,
        logging_on: true,
        ..args()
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
        ..args()
    });
    assert!(!inst.c.is_null());
    assert!(inst.records().is_empty());
    let inst = instantiate_with(InstantiateArgs {
        resources: Some("http://example.com/resources"),
        logging_on: true,
        ..args()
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
// 7. Independent instances
// ---------------------------------------------------------------------------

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
