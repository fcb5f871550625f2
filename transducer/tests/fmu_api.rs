//! Transducer through its C symbols, as an importer uses it: the cdylib
//! (target/<profile>/deps/libtransducer.so, built by `cargo test` with the
//! lib target) loaded with libloading. Small on purpose: the call-sequence
//! table, pointer checks and panic guard are the layer's, tested in
//! fmi-export/tests; these check what is Transducer's own.
//!
//! The logger: stable Rust cannot define a C-variadic function, so
//! `collect` takes the five fixed arguments and is transmuted to the
//! variadic `fmi2CallbackLogger` type, sound on x86-64 System V and AArch64
//! (fixed arguments are passed alike; `collect` reads no variadic ones, and
//! the layer escapes '%' so the message has no conversions).

use std::ffi::{CStr, CString};
use std::os::raw::c_void;
use std::sync::{Mutex, OnceLock};

use fmi_export::ffi::*;
use libloading::Library;
use model_description::transducer::{guid, vr};

type Vr = *const fmi2ValueReference;

struct Api {
    _lib: Library,
    instantiate: unsafe extern "C" fn(
        fmi2String,
        fmi2Type,
        fmi2String,
        fmi2String,
        *const fmi2CallbackFunctions,
        fmi2Boolean,
        fmi2Boolean,
    ) -> fmi2Component,
    free_instance: unsafe extern "C" fn(fmi2Component),
    setup_experiment: unsafe extern "C" fn(
        fmi2Component,
        fmi2Boolean,
        fmi2Real,
        fmi2Real,
        fmi2Boolean,
        fmi2Real,
    ) -> fmi2Status,
    enter_init: unsafe extern "C" fn(fmi2Component) -> fmi2Status,
    exit_init: unsafe extern "C" fn(fmi2Component) -> fmi2Status,
    reset: unsafe extern "C" fn(fmi2Component) -> fmi2Status,
    get_real: unsafe extern "C" fn(fmi2Component, Vr, usize, *mut fmi2Real) -> fmi2Status,
    set_real: unsafe extern "C" fn(fmi2Component, Vr, usize, *const fmi2Real) -> fmi2Status,
    set_input_derivatives: unsafe extern "C" fn(
        fmi2Component,
        Vr,
        usize,
        *const fmi2Integer,
        *const fmi2Real,
    ) -> fmi2Status,
    get_output_derivatives: unsafe extern "C" fn(
        fmi2Component,
        Vr,
        usize,
        *const fmi2Integer,
        *mut fmi2Real,
    ) -> fmi2Status,
    do_step: unsafe extern "C" fn(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean) -> fmi2Status,
    get_state: unsafe extern "C" fn(fmi2Component, *mut fmi2FMUstate) -> fmi2Status,
    set_state: unsafe extern "C" fn(fmi2Component, fmi2FMUstate) -> fmi2Status,
    free_state: unsafe extern "C" fn(fmi2Component, *mut fmi2FMUstate) -> fmi2Status,
}

fn api() -> &'static Api {
    static API: OnceLock<Api> = OnceLock::new();
    API.get_or_init(|| {
        let exe = std::env::current_exe().unwrap();
        let deps = exe.parent().unwrap();
        let name = libloading::library_filename("transducer");
        let path = [deps.join(&name), deps.parent().unwrap().join(&name)]
            .into_iter()
            .find(|p| p.exists())
            .expect("libtransducer.so next to the test binary: run `cargo test -p transducer`");
        // SAFETY: loading the library runs no initialisers with
        // preconditions; the symbols have the FMI 2.0 signatures
        // (fmi2FunctionTypes.h) and are kept with the library.
        unsafe {
            let lib = Library::new(&path).unwrap();
            macro_rules! sym {
                ($name:literal) => {
                    *lib.get(concat!($name, "\0").as_bytes()).unwrap()
                };
            }
            Api {
                instantiate: sym!("fmi2Instantiate"),
                free_instance: sym!("fmi2FreeInstance"),
                setup_experiment: sym!("fmi2SetupExperiment"),
                enter_init: sym!("fmi2EnterInitializationMode"),
                exit_init: sym!("fmi2ExitInitializationMode"),
                reset: sym!("fmi2Reset"),
                get_real: sym!("fmi2GetReal"),
                set_real: sym!("fmi2SetReal"),
                set_input_derivatives: sym!("fmi2SetRealInputDerivatives"),
                get_output_derivatives: sym!("fmi2GetRealOutputDerivatives"),
                do_step: sym!("fmi2DoStep"),
                get_state: sym!("fmi2GetFMUstate"),
                set_state: sym!("fmi2SetFMUstate"),
                free_state: sym!("fmi2FreeFMUstate"),
                _lib: lib,
            }
        }
    })
}

#[derive(Default)]
struct Log(Mutex<Vec<String>>);

unsafe extern "C" fn collect(
    env: fmi2ComponentEnvironment,
    _instance: fmi2String,
    _status: fmi2Status,
    _category: fmi2String,
    message: fmi2String,
) {
    // SAFETY: `env` is the test's `Log`, alive as long as the instance; the
    // message is NUL-terminated.
    unsafe {
        let log = &*(env as *const Log);
        let m = CStr::from_ptr(message).to_string_lossy().into_owned();
        log.0
            .lock()
            .unwrap()
            .push(m.replace("%%", "%").replace("##", "#"));
    }
}

type Fixed =
    unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String);
type Variadic = unsafe extern "C" fn(
    fmi2ComponentEnvironment,
    fmi2String,
    fmi2Status,
    fmi2String,
    fmi2String,
    ...
);

/// An instance with its log; freed on drop. Every wrapper passes valid
/// buffers of the stated lengths.
struct Inst {
    c: fmi2Component,
    log: Box<Log>,
}

impl Drop for Inst {
    fn drop(&mut self) {
        if !self.c.is_null() {
            // SAFETY: a live component, freed once.
            unsafe { (api().free_instance)(self.c) }
        }
    }
}

fn instantiate(guid_text: &str) -> Inst {
    let log = Box::<Log>::default();
    let name = CString::new("transducer").unwrap();
    let g = CString::new(guid_text).unwrap();
    let res = CString::new("file:///tmp/transducer-tests/resources").unwrap();
    let callbacks = fmi2CallbackFunctions {
        // SAFETY: see the module documentation.
        logger: Some(unsafe { std::mem::transmute::<Fixed, Variadic>(collect) }),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: &*log as *const Log as *mut c_void,
    };
    // SAFETY: valid strings and callbacks for the duration of the call.
    let c = unsafe {
        (api().instantiate)(
            name.as_ptr(),
            fmi2CoSimulation,
            g.as_ptr(),
            res.as_ptr(),
            &callbacks,
            fmi2False,
            fmi2False,
        )
    };
    Inst { c, log }
}

impl Inst {
    fn messages(&self) -> Vec<String> {
        self.log.0.lock().unwrap().clone()
    }
    fn set(&self, r: u32, x: f64) -> fmi2Status {
        // SAFETY: one value reference, one value.
        unsafe { (api().set_real)(self.c, &r, 1, &x) }
    }
    fn get(&self, r: u32) -> f64 {
        let mut x = f64::NAN;
        // SAFETY: one value reference, one out value.
        assert_eq!(unsafe { (api().get_real)(self.c, &r, 1, &mut x) }, fmi2OK);
        x
    }
    fn set_derivative(&self, r: u32, x: f64) -> fmi2Status {
        let order: fmi2Integer = 1;
        // SAFETY: one entry each.
        unsafe { (api().set_input_derivatives)(self.c, &r, 1, &order, &x) }
    }
    fn output_derivative(&self, r: u32, order: i32) -> (fmi2Status, f64) {
        let mut x = f64::NAN;
        // SAFETY: one entry each.
        let s = unsafe { (api().get_output_derivatives)(self.c, &r, 1, &order, &mut x) };
        (s, x)
    }
    fn init(&self, params: &[(u32, f64)]) -> fmi2Status {
        // SAFETY: a live component.
        unsafe {
            assert_eq!(
                (api().setup_experiment)(self.c, fmi2False, 0.0, 0.0, fmi2False, 0.0),
                fmi2OK
            );
            assert_eq!((api().enter_init)(self.c), fmi2OK);
            for &(r, x) in params {
                assert_eq!(self.set(r, x), fmi2OK, "{:?}", self.messages());
            }
            (api().exit_init)(self.c)
        }
    }
    fn step(&self, t: f64, h: f64) -> fmi2Status {
        // SAFETY: a live component.
        unsafe { (api().do_step)(self.c, t, h, fmi2True) }
    }
}

/// A 10 V, 1 MHz sine with its derivative, 100 steps per period over
/// `steps` steps from `k0`; returns face.x after each step.
fn drive(inst: &Inst, k0: usize, steps: usize) -> Vec<f64> {
    let (w, h) = (2.0 * std::f64::consts::PI * 1e6, 1e-8);
    (k0..k0 + steps)
        .map(|k| {
            let t = k as f64 * h;
            assert_eq!(inst.set(vr::SOURCE_VOLTAGE, 10.0 * (w * t).sin()), fmi2OK);
            assert_eq!(
                inst.set_derivative(vr::SOURCE_VOLTAGE, 10.0 * w * (w * t).cos()),
                fmi2OK
            );
            assert_eq!(inst.step(t, h), fmi2OK);
            inst.get(vr::FACE_X)
        })
        .collect()
}

#[test]
fn defaults_and_calculated_parameters() {
    let inst = instantiate(guid());
    assert!(!inst.c.is_null());
    assert_eq!(inst.init(&[]), fmi2OK);
    let fs = inst.get(vr::BVD_SERIES_RESONANCE);
    assert!((fs / 1e6 - 1.0).abs() < 1e-5, "{fs}");
    let fp = inst.get(vr::BVD_PARALLEL_RESONANCE);
    assert!(
        (fp / (fs * (1.0 + 0.5 / 1.5_f64).sqrt()) - 1.0).abs() < 1e-14,
        "{fp}"
    );
    assert!((inst.get(vr::BVD_QUALITY_FACTOR) - 6.366).abs() < 1e-3);
    assert_eq!(inst.get(vr::FACE_X), 0.0, "starts at rest");
}

#[test]
fn a_wrong_guid_is_refused() {
    let inst = instantiate("{00000000-0000-0000-0000-000000000000}");
    assert!(inst.c.is_null());
}

/// Goal: bad parameters are refused with fmi2Error and a message naming
/// the parameter and its range; the instance stays usable.
#[test]
fn bad_parameters_are_refused_with_name_and_range() {
    let inst = instantiate(guid());
    // SAFETY: a live component.
    unsafe { assert_eq!((api().enter_init)(inst.c), fmi2OK) };
    for (r, x, name) in [
        (vr::BVD_C1, -1e-9, "bvd.C1"),
        (vr::BVD_R1, 0.0, "bvd.R1"),
        (vr::SOURCE_RESISTANCE, f64::NAN, "source.resistance"),
        (vr::BVD_FORCE_FACTOR, 1e12, "bvd.forceFactor"),
    ] {
        assert_eq!(inst.set(r, x), fmi2Error, "{name} = {x}");
        let m = inst.messages();
        let last = m.last().expect("a logged message");
        assert!(
            last.contains(&format!("'{name}'")) && last.contains("allowed range ["),
            "{last}"
        );
    }
    assert_eq!(inst.set(vr::BVD_C1, 1e-9), fmi2OK, "still usable");
    // SAFETY: a live component.
    assert_eq!(unsafe { (api().exit_init)(inst.c) }, fmi2OK);
    assert_eq!(inst.set(vr::BVD_L1, 1e-6), fmi2Error, "fixed after init");
    assert!(inst
        .messages()
        .last()
        .unwrap()
        .contains("'bvd.L1' is a fixed parameter"));
    assert_eq!(inst.set(vr::FACE_X, 1.0), fmi2Error, "an output");
}

/// Goal: the output derivatives are the outputs' time derivatives, and
/// fmi2Reset and fmi2SetFMUstate reproduce a run bit for bit.
#[test]
fn derivatives_reset_and_states() {
    let inst = instantiate(guid());
    assert_eq!(inst.init(&[]), fmi2OK);
    let first = drive(&inst, 0, 1000);
    let peak = first.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    assert!((5e-9..20e-9).contains(&peak), "{peak}");

    let (s, dx) = inst.output_derivative(vr::FACE_X, 1);
    assert_eq!(s, fmi2OK);
    assert_eq!(dx, inst.get(vr::FACE_V));
    // d(face.v)/dt against a forward difference of face.v over 1 ns (error
    // about w h / 2 = 3e-3 relative).
    let (s, a) = inst.output_derivative(vr::FACE_V, 1);
    assert_eq!(s, fmi2OK);
    assert_eq!(inst.output_derivative(vr::FACE_X, 2).0, fmi2Error);
    assert_eq!(inst.output_derivative(vr::SOURCE_CURRENT, 1).0, fmi2Error);

    let mut state: fmi2FMUstate = std::ptr::null_mut();
    // SAFETY: a live component and an out pointer.
    assert_eq!(unsafe { (api().get_state)(inst.c, &mut state) }, fmi2OK);
    let v0 = inst.get(vr::FACE_V);
    let h = 1e-9;
    let (w, t) = (2.0 * std::f64::consts::PI * 1e6, 1000.0 * 1e-8);
    assert_eq!(inst.set(vr::SOURCE_VOLTAGE, 10.0 * (w * t).sin()), fmi2OK);
    assert_eq!(
        inst.set_derivative(vr::SOURCE_VOLTAGE, 10.0 * w * (w * t).cos()),
        fmi2OK
    );
    assert_eq!(inst.step(t, h), fmi2OK);
    let fd = (inst.get(vr::FACE_V) - v0) / h;
    assert!((fd - a).abs() < 1e-2 * a.abs(), "{fd} vs {a}");

    // SAFETY: the state saved above, freed once.
    unsafe {
        assert_eq!((api().set_state)(inst.c, state), fmi2OK);
        assert_eq!((api().free_state)(inst.c, &mut state), fmi2OK);
    }
    let cont = drive(&inst, 1000, 200);
    // SAFETY: a live component.
    assert_eq!(unsafe { (api().reset)(inst.c) }, fmi2OK);
    assert_eq!(inst.init(&[]), fmi2OK);
    let again = drive(&inst, 0, 1200);
    assert_eq!(again[..1000], first[..]);
    assert_eq!(again[1000..], cont[..]);
}
