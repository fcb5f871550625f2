//! Getting and setting values: NULL and empty arguments, unknown value
//! references, parameter ranges and the checks across fields at exitInit,
//! refused inputs, the scene file, and the parameters beyond the paper
//! (automatic spacing, subnormal flushing, single precision).

use super::*;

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
            ..args()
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
        ..args()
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

/// Goal: the absorbing faces through the FMU: a layer that does not fit is
/// refused at initialization by an fmi2Error whose logged message names
/// the parameter and the allowed range; the instance is then usable after
/// a reset, and a layer that fits initializes and steps.
/// Setup: the small scene (50 mm wide at l0 = 1 mm), both sides absorbing
/// with 30 mm layers (60 mm together, wider than the plate), then 5 mm.
/// Reference: the statuses and the message. Tolerance: exact.
#[test]
fn absorbing_faces_through_the_fmu() {
    let inst = instantiate("absorbing");
    assert_eq!(inst.setup_experiment(0.0, Some(1.5e-5)), fmi2OK);
    assert_eq!(inst.enter_init(), fmi2OK);
    let sides = |layer: f64| {
        Setup::small(1.5e-5)
            .integer(vr::BOUNDARY_LEFT, 1)
            .integer(vr::BOUNDARY_RIGHT, 1)
            .real(vr::BOUNDARY_LAYER, layer)
    };
    inst.set_parameters(&sides(0.03));
    let s = inst.exit_init();
    assert_error_logged(&inst, s, &["boundary.layer", "allowed range"]);
    assert_eq!(inst.reset(), fmi2OK);
    inst.init(&sides(0.005));
    assert_eq!(inst.set_reals(&[vr::DRIVE_AMPLITUDE], &[1e-8]), fmi2OK);
    let out = inst.run(0.0, 5e-8, 100);
    assert!(out.iter().all(|(_, o)| o.iter().all(|x| x.is_finite())));
}
