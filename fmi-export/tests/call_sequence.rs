//! Illegal call sequences, bad arguments, error escalation and panics.

mod common;

use common::*;
use fmi_export::ffi::*;

/// The last message must be an illegal-call-sequence error of `func`.
fn assert_illegal(inst: &Inst, func: &str, state: &str) {
    let r = inst.records();
    let last = r.last().unwrap_or_else(|| panic!("{func}: nothing logged"));
    assert_eq!(last.status, fmi2Error);
    assert_eq!(last.category, "logStatusError");
    assert!(
        last.text()
            .starts_with(&format!("{func}: illegal call sequence (state {state})")),
        "{last:?}"
    );
}

#[test]
fn illegal_calls_return_error_and_change_nothing() {
    let fmu = Fmu::load();
    let inst = fmu.instantiate("seq");
    let mut st: fmi2FMUstate = std::ptr::null_mut();

    // Instantiated.
    assert_eq!(inst.step(0.0, 0.1), fmi2Error);
    assert_illegal(&inst, "fmi2DoStep", "Instantiated");
    assert_eq!(inst.exit_init(), fmi2Error);
    assert_illegal(&inst, "fmi2ExitInitializationMode", "Instantiated");
    assert_eq!(inst.get_reals(&[X]).0, fmi2Error);
    assert_illegal(&inst, "fmi2GetReal", "Instantiated");
    assert_eq!(inst.terminate(), fmi2Error);
    assert_illegal(&inst, "fmi2Terminate", "Instantiated");
    assert_eq!(inst.real_status(fmi2LastSuccessfulTime).0, fmi2Error);
    assert_illegal(&inst, "fmi2GetRealStatus", "Instantiated");
    assert_eq!(inst.cancel_step(), fmi2Error);
    assert_illegal(&inst, "fmi2CancelStep", "Instantiated");

    // Initialization mode.
    assert_eq!(inst.setup(0.0), fmi2OK);
    assert_eq!(inst.enter_init(), fmi2OK);
    assert_eq!(inst.step(0.0, 0.1), fmi2Error);
    assert_illegal(&inst, "fmi2DoStep", "InitializationMode");
    assert_eq!(inst.setup(0.0), fmi2Error);
    assert_illegal(&inst, "fmi2SetupExperiment", "InitializationMode");
    assert_eq!(inst.enter_init(), fmi2Error);
    assert_illegal(&inst, "fmi2EnterInitializationMode", "InitializationMode");
    assert_eq!(inst.terminate(), fmi2Error);
    assert_illegal(&inst, "fmi2Terminate", "InitializationMode");
    assert_eq!(
        inst.get_reals(&[X]).0,
        fmi2OK,
        "getters are allowed from here on"
    );

    // StepComplete.
    assert_eq!(inst.exit_init(), fmi2OK);
    assert_eq!(inst.setup(0.0), fmi2Error);
    assert_illegal(&inst, "fmi2SetupExperiment", "StepComplete");
    assert_eq!(inst.enter_init(), fmi2Error);
    assert_illegal(&inst, "fmi2EnterInitializationMode", "StepComplete");
    assert_eq!(inst.exit_init(), fmi2Error);
    assert_illegal(&inst, "fmi2ExitInitializationMode", "StepComplete");
    assert_eq!(inst.cancel_step(), fmi2Error);
    assert_illegal(&inst, "fmi2CancelStep", "StepComplete");
    assert!(inst.logged("no step is ever in progress"));
    assert_eq!(
        inst.step(0.0, 0.1),
        fmi2OK,
        "still StepComplete after all that"
    );

    // Terminated.
    assert_eq!(inst.terminate(), fmi2OK);
    assert_eq!(inst.step(0.1, 0.1), fmi2Error);
    assert_illegal(&inst, "fmi2DoStep", "Terminated");
    assert_eq!(inst.set_reals(&[U], &[1.0]), fmi2Error);
    assert_illegal(&inst, "fmi2SetReal", "Terminated");
    assert_eq!(inst.set_integers(&[MODE], &[0]), fmi2Error);
    assert_illegal(&inst, "fmi2SetInteger", "Terminated");
    assert_eq!(inst.terminate(), fmi2Error);
    assert_illegal(&inst, "fmi2Terminate", "Terminated");
    assert_eq!(inst.boolean_status(fmi2Terminated), (fmi2OK, fmi2False));
    assert_eq!(
        inst.get_state(&mut st),
        fmi2OK,
        "FMU states are allowed here"
    );
    assert_eq!(inst.free_state(&mut st), fmi2OK);
    assert_eq!(inst.reset(), fmi2OK);
    assert_eq!(inst.setup(0.0), fmi2OK, "back in Instantiated");
}

#[test]
fn instantiate_refusals() {
    let fmu = Fmu::load();
    let bad_guid = fmu.instantiate_with(
        Some("g"),
        fmi2CoSimulation,
        Some("{not-the-guid}"),
        None,
        false,
    );
    assert!(bad_guid.c.is_null());
    let r = bad_guid.records();
    assert_eq!(r.len(), 1);
    assert_eq!(
        (r[0].status, r[0].category.as_str(), r[0].instance.as_str()),
        (fmi2Error, "logStatusError", "g")
    );
    assert!(r[0].text().contains("GUID mismatch"), "{r:?}");

    let me = fmu.instantiate_with(Some("me"), fmi2ModelExchange, Some(GUID), None, false);
    assert!(me.c.is_null());
    assert!(me.logged("fmi2ModelExchange is not supported"));
    let other = fmu.instantiate_with(Some("t"), 7, Some(GUID), None, false);
    assert!(other.c.is_null());
    assert!(other.logged("unknown fmuType 7"));

    let no_guid = fmu.instantiate_with(Some("n"), fmi2CoSimulation, None, None, false);
    assert!(no_guid.c.is_null());
    assert!(no_guid.logged("fmuGUID is NULL"));

    for name in [None, Some("")] {
        let anon = fmu.instantiate_with(name, fmi2CoSimulation, Some(GUID), None, false);
        assert!(anon.c.is_null());
        let r = anon.records();
        assert_eq!(r[0].instance, "?");
        assert!(r[0].text().contains("instanceName is NULL or empty"));
    }

    let refused =
        fmu.instantiate_with(Some("refuse me"), fmi2CoSimulation, Some(GUID), None, false);
    assert!(refused.c.is_null());
    assert!(refused.logged("fmi2Instantiate: this instance name is refused"));

    let guid = std::ffi::CString::new(GUID).unwrap();
    // SAFETY: NULL callbacks are checked by the layer.
    let c = unsafe {
        (fmu.instantiate)(
            c"x".as_ptr(),
            fmi2CoSimulation,
            guid.as_ptr(),
            std::ptr::null(),
            std::ptr::null(),
            0,
            0,
        )
    };
    assert!(c.is_null());
}

#[test]
fn null_component_is_an_error_everywhere() {
    let fmu = Fmu::load();
    let n = std::ptr::null_mut();
    let vr = [0u32];
    let mut r = [0.0f64];
    let mut i = [0i32];
    let mut s = [std::ptr::null()];
    let mut st: fmi2FMUstate = std::ptr::null_mut();
    let mut size = 0usize;
    let mut status = 0;
    // SAFETY: a NULL component is detected before anything is touched.
    unsafe {
        let all = [
            (fmu.set_debug_logging)(n, 1, 0, std::ptr::null()),
            (fmu.setup_experiment)(n, 0, 0.0, 0.0, 0, 0.0),
            (fmu.enter_initialization_mode)(n),
            (fmu.exit_initialization_mode)(n),
            (fmu.terminate)(n),
            (fmu.reset)(n),
            (fmu.get_real)(n, vr.as_ptr(), 1, r.as_mut_ptr()),
            (fmu.get_integer)(n, vr.as_ptr(), 1, i.as_mut_ptr()),
            (fmu.get_boolean)(n, vr.as_ptr(), 1, i.as_mut_ptr()),
            (fmu.get_string)(n, vr.as_ptr(), 1, s.as_mut_ptr()),
            (fmu.set_real)(n, vr.as_ptr(), 1, r.as_ptr()),
            (fmu.set_integer)(n, vr.as_ptr(), 1, i.as_ptr()),
            (fmu.set_boolean)(n, vr.as_ptr(), 1, i.as_ptr()),
            (fmu.set_string)(n, vr.as_ptr(), 1, s.as_ptr()),
            (fmu.get_fmu_state)(n, &mut st),
            (fmu.set_fmu_state)(n, st),
            (fmu.free_fmu_state)(n, &mut st),
            (fmu.serialized_fmu_state_size)(n, st, &mut size),
            (fmu.serialize_fmu_state)(n, st, std::ptr::null_mut(), 0),
            (fmu.de_serialize_fmu_state)(n, std::ptr::null(), 0, &mut st),
            (fmu.get_directional_derivative)(
                n,
                vr.as_ptr(),
                1,
                vr.as_ptr(),
                1,
                r.as_ptr(),
                r.as_mut_ptr(),
            ),
            (fmu.set_real_input_derivatives)(n, vr.as_ptr(), 1, i.as_ptr(), r.as_ptr()),
            (fmu.get_real_output_derivatives)(n, vr.as_ptr(), 1, i.as_ptr(), r.as_mut_ptr()),
            (fmu.do_step)(n, 0.0, 0.1, 0),
            (fmu.cancel_step)(n),
            (fmu.get_status)(n, fmi2DoStepStatus, &mut status),
            (fmu.get_real_status)(n, fmi2LastSuccessfulTime, r.as_mut_ptr()),
            (fmu.get_integer_status)(n, fmi2DoStepStatus, i.as_mut_ptr()),
            (fmu.get_boolean_status)(n, fmi2Terminated, i.as_mut_ptr()),
            (fmu.get_string_status)(n, fmi2DoStepStatus, s.as_mut_ptr()),
        ];
        assert!(all.iter().all(|s| *s == fmi2Error), "{all:?}");
        (fmu.free_instance)(n);
    }
    assert!(st.is_null());
}

#[test]
fn null_arrays_and_bad_arguments() {
    let fmu = Fmu::load();
    let inst = fmu.instantiate("args");
    inst.init(0.0, 1.0, 0.0);
    let c = inst.c;
    let vr = [X];
    let mut v = [0.0];
    let null_string: [fmi2String; 1] = [std::ptr::null()];
    let not_utf8: [fmi2String; 1] = [c"\xff\xfe".as_ptr()];
    // SAFETY: each NULL is paired with a non-zero length, which the layer
    // refuses before reading; other arrays have one element.
    unsafe {
        assert_eq!(
            (fmu.get_real)(c, std::ptr::null(), 1, v.as_mut_ptr()),
            fmi2Error
        );
        assert!(inst.logged("fmi2GetReal: vr[] or value[] is NULL, nvr = 1"));
        assert_eq!(
            (fmu.get_real)(c, vr.as_ptr(), 1, std::ptr::null_mut()),
            fmi2Error
        );
        assert_eq!(
            (fmu.set_real)(c, vr.as_ptr(), 1, std::ptr::null()),
            fmi2Error
        );
        assert_eq!(
            (fmu.get_string)(c, vr.as_ptr(), 1, std::ptr::null_mut()),
            fmi2Error
        );
        assert_eq!(
            (fmu.set_string)(c, [LABEL].as_ptr(), 1, null_string.as_ptr()),
            fmi2Error
        );
        assert!(inst.logged("fmi2SetString: value[0] is NULL"));
        assert_eq!(
            (fmu.set_string)(c, [LABEL].as_ptr(), 1, not_utf8.as_ptr()),
            fmi2Error
        );
        assert!(inst.logged("fmi2SetString: value[0] is not UTF-8"));
        assert_eq!(
            (fmu.set_debug_logging)(c, 1, 2, std::ptr::null()),
            fmi2Error
        );
        assert_eq!(
            (fmu.set_debug_logging)(c, 1, 1, null_string.as_ptr()),
            fmi2Error
        );
        assert!(inst.logged("categories[0] is NULL"));
        assert_eq!((fmu.get_fmu_state)(c, std::ptr::null_mut()), fmi2Error);
        assert_eq!((fmu.set_fmu_state)(c, std::ptr::null_mut()), fmi2Error);
        assert_eq!(
            (fmu.free_fmu_state)(c, std::ptr::null_mut()),
            fmi2OK,
            "like free(NULL)"
        );
        assert_eq!(
            (fmu.setup_experiment)(c, 0, 0.0, f64::NAN, 0, 0.0),
            fmi2Error
        );
    }
    // Step sizes and communication points.
    for (t, h) in [
        (0.0, f64::NAN),
        (0.0, 0.0),
        (0.0, -0.1),
        (0.0, f64::INFINITY),
        (f64::NAN, 0.1),
        (f64::INFINITY, 0.1),
    ] {
        inst.clear_log();
        assert_eq!(inst.step(t, h), fmi2Error, "t = {t}, h = {h}");
        assert!(
            inst.records()
                .iter()
                .any(|r| r.text().contains("fmi2DoStep: c")),
            "{:?}",
            inst.records()
        );
    }
    // None of that changed the state.
    assert_eq!(inst.step(0.0, 0.1), fmi2OK);
    // The model checks the communication point against its time; its
    // refusal is a model error of fmi2DoStep, which escalates to Error.
    assert_eq!(inst.step(0.5, 0.1), fmi2Error);
    assert!(inst.logged("currentCommunicationPoint 0.5 is not the time 0.1"));
    assert_eq!(inst.step(0.1, 0.1), fmi2Error);
    assert_illegal(&inst, "fmi2DoStep", "Error");
}

#[test]
fn value_errors_leave_the_state_alone() {
    let fmu = Fmu::load();
    let inst = fmu.instantiate("values");
    inst.init(0.0, 1.0, 0.0);
    assert_eq!(inst.set_reals(&[TAU], &[5.0]), fmi2Error);
    assert!(inst.logged("fmi2SetReal: tau is fixed after initialization"));
    assert_eq!(inst.set_reals(&[X], &[5.0]), fmi2Error);
    assert_eq!(inst.get_reals(&[42]).0, fmi2Error);
    assert_eq!(inst.get_integers(&[STEPS, 99]).0, fmi2Error);
    assert_eq!(inst.set_integers(&[STEPS], &[3]), fmi2Error);
    assert_eq!(inst.set_strings(&[LABEL], &["late"]), fmi2Error);
    // Values before the refused one were taken; the rest were not.
    assert_eq!(inst.set_reals(&[U, X, U], &[2.0, 0.0, 3.0]), fmi2Error);
    assert_eq!(inst.real(U), 2.0);
    // Still StepComplete.
    assert_eq!(inst.step(0.0, 0.1), fmi2OK);
    assert_eq!(inst.real(TAU), 1.0);
}

#[test]
fn model_errors_escalate() {
    let fmu = Fmu::load();

    // An invalid parameter makes fmi2ExitInitializationMode fail: Error.
    let inst = fmu.instantiate("bad tau");
    assert_eq!(inst.enter_init(), fmi2OK);
    assert_eq!(inst.set_reals(&[TAU], &[-1.0]), fmi2OK);
    assert_eq!(inst.exit_init(), fmi2Error);
    assert!(inst.logged("fmi2ExitInitializationMode: tau = -1 must be > 0"));
    assert_eq!(inst.exit_init(), fmi2Error);
    assert_illegal(&inst, "fmi2ExitInitializationMode", "Error");
    assert_eq!(
        inst.get_reals(&[TAU]),
        (fmi2OK, vec![-1.0]),
        "getters work in Error"
    );
    assert_eq!(inst.set_debug_logging(true, &[]), fmi2OK);
    assert_eq!(inst.reset(), fmi2OK);
    inst.init(0.0, 1.0, 0.0);
    assert_eq!(inst.step(0.0, 0.1), fmi2OK);

    // A failing step: Error, only getters, states, reset and free remain.
    let inst = fmu.instantiate("failing step");
    inst.init(0.0, 1.0, 0.0);
    assert_eq!(inst.step(0.0, 0.1), fmi2OK);
    assert_eq!(inst.set_integers(&[MODE], &[2]), fmi2OK);
    assert_eq!(inst.step(0.1, 0.1), fmi2Error);
    assert!(inst.logged("fmi2DoStep: step failed on request"));
    assert_eq!(inst.step(0.1, 0.1), fmi2Error);
    assert_illegal(&inst, "fmi2DoStep", "Error");
    assert_eq!(inst.set_reals(&[U], &[1.0]), fmi2Error);
    assert_illegal(&inst, "fmi2SetReal", "Error");
    assert_eq!(inst.terminate(), fmi2Error);
    assert_eq!(inst.get_integers(&[STEPS]), (fmi2OK, vec![1]));
    let mut st: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(inst.get_state(&mut st), fmi2OK);
    assert_eq!(inst.free_state(&mut st), fmi2OK);
    assert_eq!(inst.reset(), fmi2OK);
    inst.init(0.0, 1.0, 0.0);
    assert_eq!(inst.step(0.0, 0.1), fmi2OK);

    // A discarded step: StepFailed; the last successful time is known.
    let inst = fmu.instantiate("discard");
    inst.init(0.0, 1.0, 0.0);
    assert_eq!(inst.step(0.0, 0.5), fmi2OK);
    assert_eq!(inst.set_integers(&[MODE], &[1]), fmi2OK);
    assert_eq!(inst.step(0.5, 0.5), fmi2Discard);
    assert_eq!(inst.step(0.5, 0.5), fmi2Error);
    assert_illegal(&inst, "fmi2DoStep", "StepFailed");
    assert_eq!(inst.real_status(fmi2LastSuccessfulTime), (fmi2OK, 0.5));
    assert_eq!(inst.boolean_status(fmi2Terminated), (fmi2OK, fmi2False));
    assert_eq!(inst.get_reals(&[X]).0, fmi2OK);
    assert_eq!(inst.terminate(), fmi2OK);

    // A fatal step: nothing but fmi2FreeInstance.
    let mut inst = fmu.instantiate("fatal step");
    inst.init(0.0, 1.0, 0.0);
    assert_eq!(inst.set_integers(&[MODE], &[4]), fmi2OK);
    assert_eq!(inst.step(0.0, 0.1), fmi2Fatal);
    assert_eq!(inst.get_reals(&[X]).0, fmi2Error);
    assert_illegal(&inst, "fmi2GetReal", "Fatal");
    assert_eq!(inst.reset(), fmi2Error);
    inst.free();
}

#[test]
fn a_panicking_model_becomes_fatal() {
    let fmu = Fmu::load();
    let mut inst = fmu.instantiate("panic");
    inst.init(0.0, 1.0, 0.0);
    assert_eq!(inst.step(0.0, 0.1), fmi2OK);
    assert_eq!(inst.set_integers(&[MODE], &[666]), fmi2Fatal);
    let r = inst.records();
    let fatal = r.last().expect("logged");
    assert_eq!(
        (fatal.status, fatal.category.as_str()),
        (fmi2Fatal, "logStatusFatal")
    );
    assert!(
        fatal
            .text()
            .contains("fmi2SetInteger: panic: mode 666 requested"),
        "{fatal:?}"
    );

    let mut st: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(inst.step(0.1, 0.1), fmi2Error);
    assert_illegal(&inst, "fmi2DoStep", "Fatal");
    assert_eq!(inst.get_reals(&[X]).0, fmi2Error);
    assert_eq!(inst.get_state(&mut st), fmi2Error);
    assert_eq!(inst.reset(), fmi2Error);
    assert_eq!(inst.set_debug_logging(true, &[]), fmi2Error);
    assert_eq!(inst.terminate(), fmi2Error);
    assert!(st.is_null());
    inst.free();

    // The host survived; a new instance works.
    let other = fmu.instantiate("after panic");
    other.init(0.0, 1.0, 0.0);
    assert_eq!(other.step(0.0, 0.1), fmi2OK);
}
