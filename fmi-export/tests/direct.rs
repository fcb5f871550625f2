//! The generic shim functions called directly (no shared library), with a
//! scripted model whose next failure is chosen through a value reference:
//! how model results of every status map to fmi2Status and states.

mod common;

use std::ffi::CString;
use std::os::raw::c_void;

use common::{collecting_logger, Collector, Record};
use fmi_export::ffi::*;
use fmi_export::shim;
use fmi_export::{Fmi2Model, InstanceInfo, Log, ModelError, Phase, Status, ValueRef};

const GUID: &str = "{scripted}";
const CAT: &str = "logScript";
const CATEGORIES: &[&str] = &[
    "logEvents",
    "logStatusWarning",
    "logStatusError",
    "logStatusFatal",
    "logAll",
    CAT,
];

// Where the next failure happens (Integer vr 1 = where * 10 + status).
const SETUP: i32 = 1;
const EXIT_INIT: i32 = 3;
const DO_STEP: i32 = 4;
const TERMINATE: i32 = 5;
const RESET: i32 = 6;
const SET_REAL: i32 = 7;
const GET_REAL: i32 = 8;
const SET_STATE: i32 = 9;
const LOG_WARNING_IN_STEP: i32 = 10;

fn status_of(code: i32) -> Status {
    [
        Status::Ok,
        Status::Warning,
        Status::Discard,
        Status::Error,
        Status::Fatal,
    ][code as usize]
}

struct Scripted {
    fail: Option<(i32, Status)>,
    time: f64,
    x: f64,
    panic_on_drop: bool,
}

impl Scripted {
    fn take(&mut self, at: i32) -> Result<(), ModelError> {
        match self.fail {
            Some((w, s)) if w == at => {
                self.fail = None;
                Err(ModelError {
                    status: s,
                    category: CAT,
                    message: format!("scripted {s:?} at {at}"),
                    unchanged: false,
                })
            }
            _ => Ok(()),
        }
    }
}

impl Drop for Scripted {
    fn drop(&mut self) {
        if self.panic_on_drop {
            panic!("drop panics");
        }
    }
}

impl Fmi2Model for Scripted {
    const MODEL_IDENTIFIER: &'static str = "scripted";
    const LOG_CATEGORIES: &'static [&'static str] = CATEGORIES;
    type State = (f64, f64);

    fn guid() -> &'static str {
        GUID
    }
    fn instantiate(info: &InstanceInfo, _log: &dyn Log) -> Result<Self, ModelError> {
        if info.instance_name == "panic" {
            panic!("instantiate panics");
        }
        Ok(Scripted {
            fail: None,
            time: 0.0,
            x: 0.0,
            panic_on_drop: false,
        })
    }
    fn setup_experiment(
        &mut self,
        _: Option<f64>,
        t: f64,
        _: Option<f64>,
        _: &dyn Log,
    ) -> Result<(), ModelError> {
        self.time = t;
        self.take(SETUP)
    }
    fn enter_initialization_mode(&mut self, _: &dyn Log) -> Result<(), ModelError> {
        Ok(())
    }
    fn exit_initialization_mode(&mut self, _: &dyn Log) -> Result<(), ModelError> {
        self.take(EXIT_INIT)
    }
    fn do_step(&mut self, _t: f64, h: f64, _: bool, log: &dyn Log) -> Result<(), ModelError> {
        if self.fail == Some((LOG_WARNING_IN_STEP, Status::Ok)) {
            self.fail = None;
            log.log(Status::Warning, CAT, "just a warning");
        }
        self.take(DO_STEP)?;
        self.time += h;
        self.x += h;
        Ok(())
    }
    fn terminate(&mut self, _: &dyn Log) -> Result<(), ModelError> {
        self.take(TERMINATE)
    }
    fn reset(&mut self, _: &dyn Log) -> Result<(), ModelError> {
        self.time = 0.0;
        self.x = 0.0;
        self.take(RESET)
    }
    fn time(&self) -> f64 {
        self.time
    }
    fn get_real(&self, vr: ValueRef, _: Phase) -> Result<f64, ModelError> {
        match (vr, self.fail) {
            (0, Some((GET_REAL, s))) => Err(ModelError {
                status: s,
                category: CAT,
                message: "scripted get".into(),
                unchanged: false,
            }),
            (0 | 1, _) => Ok(self.x),
            _ => Err(ModelError::error(CAT, "unknown")),
        }
    }
    fn get_integer(&self, _: ValueRef, _: Phase) -> Result<i32, ModelError> {
        Ok(0)
    }
    fn get_boolean(&self, _: ValueRef, _: Phase) -> Result<bool, ModelError> {
        Ok(false)
    }
    fn get_string(&self, _: ValueRef, phase: Phase) -> Result<String, ModelError> {
        Ok(format!("{phase:?}"))
    }
    fn set_real(&mut self, _: ValueRef, v: f64, _: Phase, _: &dyn Log) -> Result<(), ModelError> {
        self.take(SET_REAL)?;
        self.x = v;
        Ok(())
    }
    fn set_integer(
        &mut self,
        vr: ValueRef,
        v: i32,
        _: Phase,
        _: &dyn Log,
    ) -> Result<(), ModelError> {
        match vr {
            1 => self.fail = Some((v / 10, status_of(v % 10))),
            2 => self.panic_on_drop = v != 0,
            _ => return Err(ModelError::error(CAT, "unknown")),
        }
        Ok(())
    }
    fn set_boolean(
        &mut self,
        _: ValueRef,
        _: bool,
        _: Phase,
        _: &dyn Log,
    ) -> Result<(), ModelError> {
        Ok(())
    }
    fn set_string(
        &mut self,
        _: ValueRef,
        _: &str,
        _: Phase,
        _: &dyn Log,
    ) -> Result<(), ModelError> {
        Ok(())
    }
    fn set_real_input_derivative(
        &mut self,
        _: ValueRef,
        _: i32,
        _: f64,
        _: Phase,
    ) -> Result<(), ModelError> {
        Ok(())
    }
    fn get_real_output_derivative(&self, _: ValueRef, _: i32) -> Result<f64, ModelError> {
        Ok(0.0)
    }
    fn get_state(&self) -> (f64, f64) {
        (self.time, self.x)
    }
    fn set_state(&mut self, s: &(f64, f64)) -> Result<(), ModelError> {
        self.take(SET_STATE)?;
        (self.time, self.x) = *s;
        Ok(())
    }
    fn serialize_state(s: &(f64, f64)) -> Vec<u8> {
        [s.0.to_le_bytes(), s.1.to_le_bytes()].concat()
    }
    fn deserialize_state(b: &[u8]) -> Result<(f64, f64), ModelError> {
        if b.len() != 16 {
            return Err(ModelError::error(CAT, "need 16 bytes"));
        }
        let f = |i: usize| f64::from_le_bytes(b[i..i + 8].try_into().unwrap());
        Ok((f(0), f(8)))
    }
}

/// A hand-written exported shim is one line (a real FMU adds `#[no_mangle]`
/// and the name `fmi2DoStep`).
unsafe extern "C" fn hand_written_do_step(
    c: fmi2Component,
    t: fmi2Real,
    h: fmi2Real,
    no_prior: fmi2Boolean,
) -> fmi2Status {
    unsafe { shim::fmi2_do_step::<Scripted>(c, t, h, no_prior) }
}

struct Direct {
    c: fmi2Component,
    log: Box<Collector>,
}

impl Direct {
    fn new(name: &str) -> Direct {
        let log = Box::<Collector>::default();
        let c = instantiate::<Scripted>(name, &log);
        assert!(!c.is_null());
        Direct { c, log }
    }
    fn records(&self) -> Vec<Record> {
        self.log.records.lock().unwrap().clone()
    }
    fn logged(&self, needle: &str) -> bool {
        self.records().iter().any(|r| r.text().contains(needle))
    }
    fn script(&self, at: i32, status: Status) {
        assert_eq!(self.set_int(1, at * 10 + status as i32), fmi2OK);
    }
    fn set_int(&self, vr: u32, v: i32) -> fmi2Status {
        // SAFETY: a live component and one-element arrays.
        unsafe { shim::fmi2_set_integer::<Scripted>(self.c, [vr].as_ptr(), 1, [v].as_ptr()) }
    }
    fn set_real(&self, v: f64) -> fmi2Status {
        // SAFETY: a live component and one-element arrays.
        unsafe { shim::fmi2_set_real::<Scripted>(self.c, [0].as_ptr(), 1, [v].as_ptr()) }
    }
    fn get_reals(&self, vrs: &[u32]) -> (fmi2Status, Vec<f64>) {
        let mut v = vec![-1.0; vrs.len()];
        // SAFETY: a live component and arrays of `vrs.len()` elements.
        let s = unsafe {
            shim::fmi2_get_real::<Scripted>(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr())
        };
        (s, v)
    }
    fn phase(&self) -> String {
        let mut p = std::ptr::null();
        // SAFETY: a live component; the string is read right away.
        unsafe {
            assert_eq!(
                shim::fmi2_get_string::<Scripted>(self.c, [0].as_ptr(), 1, &mut p),
                fmi2OK
            );
            std::ffi::CStr::from_ptr(p).to_str().unwrap().to_owned()
        }
    }
    fn setup(&self) -> fmi2Status {
        // SAFETY: a live component.
        unsafe { shim::fmi2_setup_experiment::<Scripted>(self.c, 0, 0.0, 0.0, 0, 0.0) }
    }
    fn enter(&self) -> fmi2Status {
        // SAFETY: a live component.
        unsafe { shim::fmi2_enter_initialization_mode::<Scripted>(self.c) }
    }
    fn exit(&self) -> fmi2Status {
        // SAFETY: a live component.
        unsafe { shim::fmi2_exit_initialization_mode::<Scripted>(self.c) }
    }
    fn init(&self) {
        assert_eq!(
            (self.setup(), self.enter(), self.exit()),
            (fmi2OK, fmi2OK, fmi2OK)
        );
    }
    fn step(&self, t: f64) -> fmi2Status {
        // SAFETY: a live component.
        unsafe { hand_written_do_step(self.c, t, 0.5, 0) }
    }
    fn terminate(&self) -> fmi2Status {
        // SAFETY: a live component.
        unsafe { shim::fmi2_terminate::<Scripted>(self.c) }
    }
    fn reset(&self) -> fmi2Status {
        // SAFETY: a live component.
        unsafe { shim::fmi2_reset::<Scripted>(self.c) }
    }
}

impl Drop for Direct {
    fn drop(&mut self) {
        // SAFETY: a live component, freed once.
        unsafe { shim::fmi2_free_instance::<Scripted>(self.c) }
    }
}

fn instantiate<M: Fmi2Model>(name: &str, log: &Collector) -> fmi2Component {
    let name = CString::new(name).unwrap();
    let guid = CString::new(M::guid()).unwrap();
    let callbacks = fmi2CallbackFunctions {
        logger: collecting_logger(),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: log as *const Collector as *mut c_void,
    };
    // SAFETY: valid strings and callbacks; `log` outlives the instance.
    unsafe {
        shim::fmi2_instantiate::<M>(
            name.as_ptr(),
            fmi2CoSimulation,
            guid.as_ptr(),
            std::ptr::null(),
            &callbacks,
            0,
            0,
        )
    }
}

#[test]
fn life_cycle_warnings_succeed_and_discard_is_an_error() {
    let d = Direct::new("w");
    // SAFETY: a live component; no categories.
    unsafe { shim::fmi2_set_debug_logging::<Scripted>(d.c, 1, 0, std::ptr::null()) };
    d.script(SETUP, Status::Warning);
    assert_eq!(d.setup(), fmi2Warning);
    assert_eq!(d.enter(), fmi2OK);
    assert_eq!(d.phase(), "InitializationMode");
    d.script(EXIT_INIT, Status::Warning);
    assert_eq!(d.exit(), fmi2Warning);
    assert!(d.logged("fmi2ExitInitializationMode: scripted Warning"));
    assert_eq!(d.phase(), "StepComplete");
    d.script(DO_STEP, Status::Warning);
    assert_eq!(d.step(0.0), fmi2Warning);
    assert_eq!(d.step(0.5), fmi2OK, "still StepComplete");
    d.script(LOG_WARNING_IN_STEP, Status::Ok);
    assert_eq!(d.step(1.0), fmi2Warning, "a logged warning raises fmi2OK");
    assert_eq!(d.step(1.5), fmi2OK);

    let d = Direct::new("discard");
    assert_eq!((d.setup(), d.enter()), (fmi2OK, fmi2OK));
    d.script(EXIT_INIT, Status::Discard);
    assert_eq!(d.exit(), fmi2Error);
    assert_eq!(d.get_reals(&[0]).0, fmi2OK, "getters work in Error");
    assert_eq!(d.phase(), "InitializationMode", "the phase the error left");
    assert_eq!(d.exit(), fmi2Error);
    assert!(d
        .records()
        .last()
        .unwrap()
        .text()
        .contains("illegal call sequence (state Error)"));
}

#[test]
fn terminate_and_reset_errors_escalate() {
    let d = Direct::new("t");
    d.init();
    d.script(TERMINATE, Status::Error);
    assert_eq!(d.terminate(), fmi2Error);
    assert_eq!(d.step(0.0), fmi2Error, "Error state");
    assert_eq!(d.reset(), fmi2OK);
    d.init();
    d.script(RESET, Status::Error);
    assert_eq!(d.reset(), fmi2Error);
    assert_eq!(d.setup(), fmi2Error, "still Error");
    assert_eq!(d.reset(), fmi2OK);
    assert!(d.phase_is_instantiated());
    d.init();
    d.script(RESET, Status::Fatal);
    assert_eq!(d.reset(), fmi2Fatal);
    assert_eq!(d.reset(), fmi2Error, "Fatal: nothing but fmi2FreeInstance");
}

impl Direct {
    fn phase_is_instantiated(&self) -> bool {
        // Getters are not allowed in Instantiated, setup is.
        self.get_reals(&[0]).0 == fmi2Error && self.setup() == fmi2OK
    }
}

#[test]
fn value_errors_map_per_function() {
    let d = Direct::new("v");
    d.init();
    d.script(SET_REAL, Status::Discard);
    assert_eq!(
        d.set_real(1.0),
        fmi2Discard,
        "Discard is defined for setters"
    );
    d.script(SET_REAL, Status::Warning);
    assert_eq!(d.set_real(2.0), fmi2Warning);
    assert_eq!(
        d.get_reals(&[0]).1,
        vec![0.0],
        "the refused values were not taken"
    );
    d.script(GET_REAL, Status::Warning);
    // A warning skips that value (left as it was) and goes on.
    assert_eq!(d.get_reals(&[0, 1]), (fmi2Warning, vec![-1.0, 0.0]));
    d.script(GET_REAL, Status::Discard);
    assert_eq!(
        d.get_reals(&[0, 1]),
        (fmi2Error, vec![-1.0, -1.0]),
        "no Discard for getters"
    );
    d.script(GET_REAL, Status::Error);
    assert_eq!(d.get_reals(&[1, 0, 1]), (fmi2Error, vec![0.0, -1.0, -1.0]));
    d.script(SET_REAL, Status::Ok);
    assert_eq!(d.step(0.0), fmi2OK, "still StepComplete");
    d.script(SET_REAL, Status::Fatal);
    assert_eq!(d.set_real(1.0), fmi2Fatal);
    assert_eq!(d.step(0.5), fmi2Error, "Fatal");
}

#[test]
fn a_failing_set_state_escalates() {
    let d = Direct::new("s");
    d.init();
    let mut st: fmi2FMUstate = std::ptr::null_mut();
    // SAFETY: a live component and a state pointer of this FMU.
    unsafe {
        assert_eq!(shim::fmi2_get_fmu_state::<Scripted>(d.c, &mut st), fmi2OK);
        d.script(SET_STATE, Status::Error);
        assert_eq!(shim::fmi2_set_fmu_state::<Scripted>(d.c, st), fmi2Error);
        assert_eq!(d.step(0.0), fmi2Error, "Error state");
        assert_eq!(shim::fmi2_set_fmu_state::<Scripted>(d.c, st), fmi2OK);
        assert_eq!(d.step(0.0), fmi2OK, "restored to StepComplete");
        assert_eq!(shim::fmi2_free_fmu_state::<Scripted>(d.c, &mut st), fmi2OK);
    }
}

#[test]
fn panics_in_instantiate_and_drop_are_contained() {
    let log = Collector::default();
    assert!(instantiate::<Scripted>("panic", &log).is_null());
    let r = log.records.lock().unwrap().clone();
    assert_eq!(r.len(), 1);
    assert_eq!(
        (r[0].status, r[0].category.as_str()),
        (fmi2Fatal, "logStatusFatal")
    );
    assert!(r[0]
        .text()
        .contains("fmi2Instantiate: panic: instantiate panics"));

    let log = Collector::default();
    let c = instantiate::<Scripted>("drop", &log);
    // SAFETY: a live component, freed once.
    unsafe {
        assert_eq!(
            shim::fmi2_set_integer::<Scripted>(c, [2].as_ptr(), 1, [1].as_ptr()),
            fmi2OK
        );
        shim::fmi2_free_instance::<Scripted>(c);
    }
    let r = log.records.lock().unwrap().clone();
    assert!(
        r.iter()
            .any(|r| r.status == fmi2Fatal
                && r.text().contains("fmi2FreeInstance: panic: drop panics")),
        "{r:?}"
    );
}

/// A model whose LOG_CATEGORIES lack the layer's.
struct Undeclared(Scripted);

impl Fmi2Model for Undeclared {
    const MODEL_IDENTIFIER: &'static str = "undeclared";
    const LOG_CATEGORIES: &'static [&'static str] = &[CAT];
    type State = (f64, f64);
    fn guid() -> &'static str {
        GUID
    }
    fn instantiate(info: &InstanceInfo, log: &dyn Log) -> Result<Self, ModelError> {
        Scripted::instantiate(info, log).map(Undeclared)
    }
    fn setup_experiment(
        &mut self,
        a: Option<f64>,
        b: f64,
        c: Option<f64>,
        l: &dyn Log,
    ) -> Result<(), ModelError> {
        self.0.setup_experiment(a, b, c, l)
    }
    fn enter_initialization_mode(&mut self, l: &dyn Log) -> Result<(), ModelError> {
        self.0.enter_initialization_mode(l)
    }
    fn exit_initialization_mode(&mut self, l: &dyn Log) -> Result<(), ModelError> {
        self.0.exit_initialization_mode(l)
    }
    fn do_step(&mut self, t: f64, h: f64, n: bool, l: &dyn Log) -> Result<(), ModelError> {
        self.0.do_step(t, h, n, l)
    }
    fn terminate(&mut self, l: &dyn Log) -> Result<(), ModelError> {
        self.0.terminate(l)
    }
    fn reset(&mut self, l: &dyn Log) -> Result<(), ModelError> {
        self.0.reset(l)
    }
    fn time(&self) -> f64 {
        self.0.time()
    }
    fn get_real(&self, vr: ValueRef, p: Phase) -> Result<f64, ModelError> {
        self.0.get_real(vr, p)
    }
    fn get_integer(&self, vr: ValueRef, p: Phase) -> Result<i32, ModelError> {
        self.0.get_integer(vr, p)
    }
    fn get_boolean(&self, vr: ValueRef, p: Phase) -> Result<bool, ModelError> {
        self.0.get_boolean(vr, p)
    }
    fn get_string(&self, vr: ValueRef, p: Phase) -> Result<String, ModelError> {
        self.0.get_string(vr, p)
    }
    fn set_real(&mut self, vr: ValueRef, v: f64, p: Phase, l: &dyn Log) -> Result<(), ModelError> {
        self.0.set_real(vr, v, p, l)
    }
    fn set_integer(
        &mut self,
        vr: ValueRef,
        v: i32,
        p: Phase,
        l: &dyn Log,
    ) -> Result<(), ModelError> {
        self.0.set_integer(vr, v, p, l)
    }
    fn set_boolean(
        &mut self,
        vr: ValueRef,
        v: bool,
        p: Phase,
        l: &dyn Log,
    ) -> Result<(), ModelError> {
        self.0.set_boolean(vr, v, p, l)
    }
    fn set_string(
        &mut self,
        vr: ValueRef,
        v: &str,
        p: Phase,
        l: &dyn Log,
    ) -> Result<(), ModelError> {
        self.0.set_string(vr, v, p, l)
    }
    fn set_real_input_derivative(
        &mut self,
        vr: ValueRef,
        o: i32,
        v: f64,
        p: Phase,
    ) -> Result<(), ModelError> {
        self.0.set_real_input_derivative(vr, o, v, p)
    }
    fn get_real_output_derivative(&self, vr: ValueRef, o: i32) -> Result<f64, ModelError> {
        self.0.get_real_output_derivative(vr, o)
    }
    fn get_state(&self) -> (f64, f64) {
        self.0.get_state()
    }
    fn set_state(&mut self, s: &(f64, f64)) -> Result<(), ModelError> {
        self.0.set_state(s)
    }
    fn serialize_state(s: &(f64, f64)) -> Vec<u8> {
        Scripted::serialize_state(s)
    }
    fn deserialize_state(b: &[u8]) -> Result<(f64, f64), ModelError> {
        Scripted::deserialize_state(b)
    }
}

#[cfg(debug_assertions)]
#[test]
fn debug_builds_refuse_undeclared_layer_categories() {
    let log = Collector::default();
    assert!(instantiate::<Undeclared>("u", &log).is_null());
    let r = log.records.lock().unwrap().clone();
    assert!(
        r[0].text()
            .contains("undeclared::LOG_CATEGORIES lacks the layer's categories"),
        "{r:?}"
    );
}
