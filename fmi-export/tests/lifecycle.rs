//! The normal life cycle of the counter FMU through its C symbols.

mod common;

use common::*;
use fmi_export::ffi::*;

#[test]
fn platform_and_version() {
    let fmu = Fmu::load();
    assert_eq!(fmu.types_platform(), "default");
    assert_eq!(fmu.version(), "2.0");
}

#[test]
fn normal_life_cycle() {
    let fmu = Fmu::load();
    let inst = fmu.instantiate("lag");
    inst.init(0.0, 2.0, 0.0);
    let h = 0.1;
    let xs = inst.run(0.0, h, 30, 1.0);
    // The exact discretisation of x' = (u - x) / tau from x(0) = 0.
    let x = f64::from_bits(*xs.last().unwrap());
    assert!((x - (1.0 - (-3.0f64 / 2.0).exp())).abs() < 1e-12, "x = {x}");
    assert_eq!(inst.get_integers(&[STEPS]), (fmi2OK, vec![30]));
    let (s, t) = inst.real_status(fmi2LastSuccessfulTime);
    assert_eq!(s, fmi2OK);
    assert!((t - 3.0).abs() < 1e-12);
    assert_eq!(inst.boolean_status(fmi2Terminated), (fmi2OK, fmi2False));
    assert_eq!(inst.terminate(), fmi2OK);
    // Outputs stay readable after fmi2Terminate.
    assert_eq!(inst.get_reals(&[X]).1[0].to_bits(), x.to_bits());
    // Nothing was logged: logging is off and nothing failed.
    assert!(inst.records().is_empty(), "{:?}", inst.records());
}

#[test]
fn integer_boolean_string_variables() {
    let fmu = Fmu::load();
    let inst = fmu.instantiate("vars");
    assert_eq!(inst.setup(0.0), fmi2OK);
    assert_eq!(inst.set_strings(&[LABEL], &["héllo %d #r1#"]), fmi2OK);
    assert_eq!(inst.set_booleans(&[FLAG], &[fmi2True]), fmi2OK);
    assert_eq!(inst.enter_init(), fmi2OK);
    assert_eq!(inst.exit_init(), fmi2OK);
    assert_eq!(
        inst.get_strings(&[LABEL, LABEL]),
        (fmi2OK, vec!["héllo %d #r1#".to_owned(); 2])
    );
    assert_eq!(inst.get_booleans(&[FLAG]), (fmi2OK, vec![fmi2True]));
    // Any non-zero C int is true.
    assert_eq!(inst.set_booleans(&[FLAG], &[7]), fmi2OK);
    assert_eq!(inst.get_booleans(&[FLAG]), (fmi2OK, vec![fmi2True]));
    assert_eq!(inst.set_booleans(&[FLAG], &[fmi2False]), fmi2OK);
    assert_eq!(inst.get_booleans(&[FLAG]), (fmi2OK, vec![fmi2False]));
    assert_eq!(inst.get_integers(&[STEPS, MODE]), (fmi2OK, vec![0, 0]));
    // Zero-length calls with NULL arrays are fine.
    // SAFETY: nvr = 0, so the NULL arrays are never read or written.
    unsafe {
        assert_eq!(
            (fmu.get_real)(inst.c, std::ptr::null(), 0, std::ptr::null_mut()),
            fmi2OK
        );
        assert_eq!(
            (fmu.set_integer)(inst.c, std::ptr::null(), 0, std::ptr::null()),
            fmi2OK
        );
        assert_eq!(
            (fmu.get_string)(inst.c, std::ptr::null(), 0, std::ptr::null_mut()),
            fmi2OK
        );
    }
}

#[test]
fn input_and_output_derivatives() {
    let fmu = Fmu::load();
    let inst = fmu.instantiate("derivatives");
    inst.init(0.0, 2.0, 0.0);
    assert_eq!(inst.set_reals(&[U], &[1.0]), fmi2OK);
    let (s, dx) = inst.get_output_derivatives(&[X], &[1]);
    assert_eq!(s, fmi2OK);
    assert_eq!(dx[0], 0.5);
    assert_eq!(inst.get_output_derivatives(&[X], &[2]).0, fmi2Error);
    assert_eq!(inst.set_input_derivatives(&[U], &[1], &[10.0]), fmi2OK);
    assert_eq!(inst.set_input_derivatives(&[X], &[1], &[1.0]), fmi2Error);
    assert_eq!(inst.step(0.0, 0.1), fmi2OK);
    assert!(
        (inst.real(U) - 2.0).abs() < 1e-12,
        "u ramps with du/dt = 10"
    );
    let mut dv = [f64::NAN];
    // SAFETY: one-element arrays.
    let s = unsafe {
        (fmu.get_directional_derivative)(
            inst.c,
            [X].as_ptr(),
            1,
            [U].as_ptr(),
            1,
            [1.0].as_ptr(),
            dv.as_mut_ptr(),
        )
    };
    assert_eq!(s, fmi2Error);
    assert!(inst.logged("fmi2GetDirectionalDerivative: not provided"));
    // Not a call-sequence problem: stepping goes on.
    assert_eq!(inst.step(0.1, 0.1), fmi2OK);
}

#[test]
fn status_getters() {
    let fmu = Fmu::load();
    let inst = fmu.instantiate("status");
    inst.init(1.5, 1.0, 0.0);
    inst.set_debug_logging(true, &[]);
    let mut st = -1;
    let mut i = -1;
    let mut s = std::ptr::null();
    // SAFETY: valid out-pointers.
    unsafe {
        assert_eq!(
            (fmu.get_status)(inst.c, fmi2DoStepStatus, &mut st),
            fmi2Discard
        );
        assert_eq!(
            (fmu.get_status)(inst.c, fmi2PendingStatus, &mut st),
            fmi2Discard
        );
        assert_eq!(
            (fmu.get_integer_status)(inst.c, fmi2LastSuccessfulTime, &mut i),
            fmi2Discard
        );
        assert_eq!(
            (fmu.get_string_status)(inst.c, fmi2PendingStatus, &mut s),
            fmi2Discard
        );
        assert_eq!((fmu.get_status)(inst.c, 42, &mut st), fmi2Error);
        assert_eq!(
            (fmu.get_real_status)(inst.c, fmi2LastSuccessfulTime, std::ptr::null_mut()),
            fmi2Error
        );
    }
    assert!(inst.logged("fmi2GetStatus(fmi2DoStepStatus): no asynchronous step is pending"));
    assert!(inst.logged("unknown fmi2StatusKind 42"));
    assert_eq!(inst.real_status(fmi2LastSuccessfulTime), (fmi2OK, 1.5));
    assert_eq!(inst.real_status(fmi2DoStepStatus).0, fmi2Discard);
    assert_eq!(inst.boolean_status(fmi2Terminated), (fmi2OK, fmi2False));
    assert_eq!(inst.boolean_status(fmi2DoStepStatus).0, fmi2Discard);
}

#[test]
fn reset_and_rerun_is_bit_identical() {
    let fmu = Fmu::load();
    let inst = fmu.instantiate("reset");
    inst.init(0.0, 0.7, 0.25);
    let first = inst.run(0.0, 0.01, 200, 3.0);
    assert_eq!(inst.reset(), fmi2OK);
    inst.init(0.0, 0.7, 0.25);
    let second = inst.run(0.0, 0.01, 200, 3.0);
    assert_eq!(first, second);
    // Reset is also allowed after fmi2Terminate.
    assert_eq!(inst.terminate(), fmi2OK);
    assert_eq!(inst.reset(), fmi2OK);
    assert_eq!(
        inst.get_integers(&[STEPS]).0,
        fmi2Error,
        "no getters in Instantiated"
    );
    inst.init(0.0, 0.7, 0.25);
    assert_eq!(inst.get_integers(&[STEPS]), (fmi2OK, vec![0]));
}

#[test]
fn two_instances_are_independent() {
    let fmu = Fmu::load();
    let reference = |tau: f64, u: f64| {
        let i = fmu.instantiate("reference");
        i.init(0.0, tau, 0.0);
        i.run(0.0, 0.05, 100, u)
    };
    let (ra, rb) = (reference(0.5, 1.0), reference(3.0, -2.0));
    let a = fmu.instantiate("a");
    let b = fmu.instantiate("b");
    a.init(0.0, 0.5, 0.0);
    b.init(0.0, 3.0, 0.0);
    a.set_reals(&[U], &[1.0]);
    b.set_reals(&[U], &[-2.0]);
    let (mut xa, mut xb) = (Vec::new(), Vec::new());
    for i in 0..100 {
        let t = i as f64 * 0.05;
        assert_eq!(a.step(t, 0.05), fmi2OK);
        xa.push(a.real(X).to_bits());
        if i == 50 {
            // An error in one instance does not affect the other.
            assert_eq!(b.set_reals(&[TAU], &[1.0]), fmi2Error);
        }
        assert_eq!(b.step(t, 0.05), fmi2OK);
        xb.push(b.real(X).to_bits());
    }
    assert_eq!((xa, xb), (ra, rb));
    assert!(a.records().is_empty());
    assert!(b.logged("tau is fixed"));
}

#[test]
fn instances_in_two_threads() {
    let fmu = Fmu::load();
    let run = |tau: f64| {
        let i = fmu.instantiate("thread");
        i.init(0.0, tau, 0.0);
        i.run(0.0, 0.01, 500, 1.0)
    };
    let (ra, rb) = (run(0.3), run(0.9));
    let (ta, tb) = std::thread::scope(|s| {
        let ha = s.spawn(|| run(0.3));
        let hb = s.spawn(|| run(0.9));
        (ha.join().unwrap(), hb.join().unwrap())
    });
    assert_eq!((ta, tb), (ra, rb));
}

#[test]
fn a_thousand_instantiate_free_cycles() {
    let fmu = Fmu::load();
    for i in 0..1000 {
        let mut inst = fmu.instantiate_with(
            Some(&format!("cycle{i}")),
            fmi2CoSimulation,
            Some(GUID),
            None,
            i % 2 == 0,
        );
        assert!(!inst.c.is_null());
        if i % 10 == 0 {
            inst.init(0.0, 1.0, 0.0);
            assert_eq!(inst.step(0.0, 0.1), fmi2OK);
            let mut st: fmi2FMUstate = std::ptr::null_mut();
            assert_eq!(inst.get_state(&mut st), fmi2OK);
            assert_eq!(inst.free_state(&mut st), fmi2OK);
            assert!(st.is_null());
        }
        inst.free();
    }
}

#[test]
fn resource_location_reaches_the_model() {
    let fmu = Fmu::load();
    let inst = fmu.instantiate_with(
        Some("res"),
        fmi2CoSimulation,
        Some(GUID),
        Some("file:///tmp/my%20fmu/resources"),
        true,
    );
    assert!(!inst.c.is_null());
    assert!(
        inst.logged(r#"resources at Some("/tmp/my fmu/resources")"#),
        "{:?}",
        inst.records()
    );
    let inst = fmu.instantiate_with(
        Some("res"),
        fmi2CoSimulation,
        Some(GUID),
        Some("http://example.org/r"),
        true,
    );
    assert!(!inst.c.is_null(), "an unusable location is only a warning");
    let w = inst
        .records()
        .into_iter()
        .find(|r| r.status == fmi2Warning)
        .expect("a warning");
    assert_eq!(w.category, "logStatusWarning");
    assert!(w.text().contains("unsupported URI scheme"));
    assert!(inst.logged("resources at None"));
}

#[test]
fn logging_filters_and_escaping() {
    let fmu = Fmu::load();
    let inst = fmu.instantiate("log");
    inst.init(0.0, 1.0, 0.0);
    assert_eq!(inst.step(0.0, 0.1), fmi2OK);
    assert!(inst.records().is_empty(), "logging is off");

    assert_eq!(inst.set_debug_logging(true, &[]), fmi2OK);
    assert_eq!(inst.step(0.1, 0.1), fmi2OK);
    let r = inst.records();
    assert!(
        r.iter()
            .any(|r| r.category == "logAll" && r.text().contains("fmi2DoStep: t = 0.1")),
        "{r:?}"
    );
    assert!(r.iter().all(|r| r.instance == "log" && r.status == fmi2OK));

    inst.clear_log();
    assert_eq!(inst.set_debug_logging(true, &["logEvents"]), fmi2OK);
    assert_eq!(inst.step(0.2, 0.1), fmi2OK);
    assert!(inst.records().is_empty(), "logAll is off now");
    assert_eq!(inst.terminate(), fmi2OK);
    assert!(inst
        .records()
        .iter()
        .any(|r| r.category == "logEvents" && r.text() == "fmi2Terminate"));
    assert_eq!(inst.reset(), fmi2OK);
    inst.init(0.0, 1.0, 0.0);

    // The model's warning text "100% sure about #r1#" arrives escaped.
    inst.clear_log();
    assert_eq!(inst.set_debug_logging(true, &["logCounter"]), fmi2OK);
    assert_eq!(inst.set_integers(&[MODE], &[3]), fmi2OK);
    assert_eq!(inst.step(0.0, 0.1), fmi2Warning);
    let w = inst
        .records()
        .into_iter()
        .find(|r| r.status == fmi2Warning)
        .expect("warning logged");
    assert_eq!(w.category, "logCounter");
    assert_eq!(w.raw, "100%% sure about ##r1##");
    assert_eq!(w.text(), "100% sure about #r1#");

    // Errors are always logged, even with logging off.
    inst.clear_log();
    assert_eq!(inst.set_debug_logging(false, &[]), fmi2OK);
    assert_eq!(inst.set_reals(&[99], &[1.0]), fmi2Error);
    let e = inst.records();
    assert_eq!(e.len(), 1, "{e:?}");
    assert_eq!(
        (e[0].status, e[0].category.as_str()),
        (fmi2Error, "logCounter")
    );
    assert!(e[0]
        .text()
        .contains("fmi2SetReal: no Real variable with value reference 99"));

    // Unknown categories are refused and change nothing.
    inst.clear_log();
    assert_eq!(
        inst.set_debug_logging(true, &["logAll", "logNoSuchThing"]),
        fmi2Error
    );
    assert!(inst.logged("unknown log category \"logNoSuchThing\""));
    inst.clear_log();
    assert_eq!(inst.step(0.1, 0.1), fmi2OK);
    assert!(inst.records().is_empty(), "logging stayed off");

    // loggingOn at instantiation enables everything.
    let on = fmu.instantiate_with(Some("on"), fmi2CoSimulation, Some(GUID), None, true);
    assert!(
        on.records().iter().any(|r| r.category == "logEvents"),
        "{:?}",
        on.records()
    );
}

#[test]
fn a_null_logger_is_allowed() {
    let fmu = Fmu::load();
    let name = c"quiet";
    let guid = std::ffi::CString::new(GUID).unwrap();
    let callbacks = fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    };
    // SAFETY: valid strings and callbacks; the component is freed once.
    unsafe {
        let c = (fmu.instantiate)(
            name.as_ptr(),
            fmi2CoSimulation,
            guid.as_ptr(),
            std::ptr::null(),
            &callbacks,
            0,
            1,
        );
        assert!(!c.is_null());
        assert_eq!(
            (fmu.do_step)(c, 0.0, 0.1, 0),
            fmi2Error,
            "illegal, logged nowhere"
        );
        assert_eq!((fmu.set_debug_logging)(c, 1, 0, std::ptr::null()), fmi2OK);
        assert_eq!((fmu.enter_initialization_mode)(c), fmi2OK);
        assert_eq!((fmu.exit_initialization_mode)(c), fmi2OK);
        assert_eq!((fmu.do_step)(c, 0.0, 0.1, 0), fmi2OK);
        (fmu.free_instance)(c);
        // Bad GUID without a logger: NULL, nothing to log to.
        let bad = (fmu.instantiate)(
            name.as_ptr(),
            fmi2CoSimulation,
            c"{x}".as_ptr(),
            std::ptr::null(),
            &callbacks,
            0,
            1,
        );
        assert!(bad.is_null());
    }
}
