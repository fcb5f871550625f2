//! A minimal FMI 2.0 importer for the integration tests: loads the counter
//! example (target/<profile>/examples/libcounter.so, built by `cargo test`
//! before the tests run) with libloading and wraps its 34 functions.
//! `cargo test --test NAME` alone does not rebuild examples: run plain
//! `cargo test -p fmi-export` after changing the layer.
//!
//! The logger callback: stable Rust cannot define a C-variadic function, so
//! `collect` is an ordinary `extern "C"` function of the five fixed
//! arguments, transmuted to the variadic `fmi2CallbackLogger` type. That is
//! sound on the C ABIs this runs on (x86-64 System V, AArch64 AAPCS): fixed
//! arguments are passed identically to variadic and non-variadic callees,
//! and `collect` never reads variadic arguments — it does not need to,
//! because the layer escapes '%' so the message has no conversions.
#![allow(dead_code)]

use std::ffi::{CStr, CString};
use std::os::raw::{c_char, c_void};
use std::path::PathBuf;
use std::sync::Mutex;

use fmi_export::ffi::*;
use libloading::Library;

pub const GUID: &str = "{8c4e810f-3df3-4a00-8276-176fa3c9f000}";

pub const U: u32 = 0;
pub const X: u32 = 1;
pub const TAU: u32 = 2;
pub const STEPS: u32 = 10;
pub const MODE: u32 = 11;
pub const FLAG: u32 = 20;
pub const LABEL: u32 = 30;

/// One message received by the logger callback.
#[derive(Debug, Clone)]
pub struct Record {
    pub instance: String,
    pub status: fmi2Status,
    pub category: String,
    /// As passed: the escaped printf format.
    pub raw: String,
}

impl Record {
    /// What a printf-style logger prints ("%%" -> "%", "##" -> "#").
    pub fn text(&self) -> String {
        self.raw.replace("%%", "%").replace("##", "#")
    }
}

/// Collects messages; reached through componentEnvironment, not a global.
#[derive(Default)]
pub struct Collector {
    pub records: Mutex<Vec<Record>>,
}

unsafe fn string(p: *const c_char) -> String {
    if p.is_null() {
        "<NULL>".into()
    } else {
        // SAFETY: the layer passes NUL-terminated strings.
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    }
}

unsafe extern "C" fn collect(
    env: fmi2ComponentEnvironment,
    instance: fmi2String,
    status: fmi2Status,
    category: fmi2String,
    message: fmi2String,
) {
    // SAFETY: `env` is the `Collector` the test passed in the callbacks and
    // outlives the instance; the strings are NUL-terminated.
    unsafe {
        let col = &*(env as *const Collector);
        col.records.lock().unwrap().push(Record {
            instance: string(instance),
            status,
            category: string(category),
            raw: string(message),
        });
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

/// The collecting logger as an `fmi2CallbackLogger` (see the module docs).
pub fn collecting_logger() -> fmi2CallbackLogger {
    // SAFETY: see the module documentation.
    Some(unsafe { std::mem::transmute::<Fixed, Variadic>(collect) })
}

macro_rules! fmu_functions {
    ($($field:ident : $sym:literal => $ty:ty;)*) => {
        pub struct Fmu {
            _lib: Library,
            $(pub $field: $ty,)*
        }

        impl Fmu {
            fn from_library(lib: Library) -> Fmu {
                // SAFETY: the symbols are the FMI 2.0 functions of the
                // counter example with exactly these C signatures; the
                // pointers are kept together with the library.
                unsafe {
                    $(let $field: $ty = *lib
                        .get::<$ty>(concat!($sym, "\0").as_bytes())
                        .unwrap_or_else(|e| panic!("{}: {e}", $sym));)*
                    Fmu { _lib: lib, $($field,)* }
                }
            }
        }
    };
}

type Vr = *const fmi2ValueReference;

fmu_functions! {
    get_types_platform: "fmi2GetTypesPlatform" => unsafe extern "C" fn() -> *const c_char;
    get_version: "fmi2GetVersion" => unsafe extern "C" fn() -> *const c_char;
    set_debug_logging: "fmi2SetDebugLogging" =>
        unsafe extern "C" fn(fmi2Component, fmi2Boolean, usize, *const fmi2String) -> fmi2Status;
    instantiate: "fmi2Instantiate" => unsafe extern "C" fn(
        fmi2String, fmi2Type, fmi2String, fmi2String, *const fmi2CallbackFunctions, fmi2Boolean, fmi2Boolean,
    ) -> fmi2Component;
    free_instance: "fmi2FreeInstance" => unsafe extern "C" fn(fmi2Component);
    setup_experiment: "fmi2SetupExperiment" => unsafe extern "C" fn(
        fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real,
    ) -> fmi2Status;
    enter_initialization_mode: "fmi2EnterInitializationMode" => unsafe extern "C" fn(fmi2Component) -> fmi2Status;
    exit_initialization_mode: "fmi2ExitInitializationMode" => unsafe extern "C" fn(fmi2Component) -> fmi2Status;
    terminate: "fmi2Terminate" => unsafe extern "C" fn(fmi2Component) -> fmi2Status;
    reset: "fmi2Reset" => unsafe extern "C" fn(fmi2Component) -> fmi2Status;
    get_real: "fmi2GetReal" => unsafe extern "C" fn(fmi2Component, Vr, usize, *mut fmi2Real) -> fmi2Status;
    get_integer: "fmi2GetInteger" => unsafe extern "C" fn(fmi2Component, Vr, usize, *mut fmi2Integer) -> fmi2Status;
    get_boolean: "fmi2GetBoolean" => unsafe extern "C" fn(fmi2Component, Vr, usize, *mut fmi2Boolean) -> fmi2Status;
    get_string: "fmi2GetString" => unsafe extern "C" fn(fmi2Component, Vr, usize, *mut fmi2String) -> fmi2Status;
    set_real: "fmi2SetReal" => unsafe extern "C" fn(fmi2Component, Vr, usize, *const fmi2Real) -> fmi2Status;
    set_integer: "fmi2SetInteger" => unsafe extern "C" fn(fmi2Component, Vr, usize, *const fmi2Integer) -> fmi2Status;
    set_boolean: "fmi2SetBoolean" => unsafe extern "C" fn(fmi2Component, Vr, usize, *const fmi2Boolean) -> fmi2Status;
    set_string: "fmi2SetString" => unsafe extern "C" fn(fmi2Component, Vr, usize, *const fmi2String) -> fmi2Status;
    get_fmu_state: "fmi2GetFMUstate" => unsafe extern "C" fn(fmi2Component, *mut fmi2FMUstate) -> fmi2Status;
    set_fmu_state: "fmi2SetFMUstate" => unsafe extern "C" fn(fmi2Component, fmi2FMUstate) -> fmi2Status;
    free_fmu_state: "fmi2FreeFMUstate" => unsafe extern "C" fn(fmi2Component, *mut fmi2FMUstate) -> fmi2Status;
    serialized_fmu_state_size: "fmi2SerializedFMUstateSize" =>
        unsafe extern "C" fn(fmi2Component, fmi2FMUstate, *mut usize) -> fmi2Status;
    serialize_fmu_state: "fmi2SerializeFMUstate" =>
        unsafe extern "C" fn(fmi2Component, fmi2FMUstate, *mut fmi2Byte, usize) -> fmi2Status;
    de_serialize_fmu_state: "fmi2DeSerializeFMUstate" =>
        unsafe extern "C" fn(fmi2Component, *const fmi2Byte, usize, *mut fmi2FMUstate) -> fmi2Status;
    get_directional_derivative: "fmi2GetDirectionalDerivative" => unsafe extern "C" fn(
        fmi2Component, Vr, usize, Vr, usize, *const fmi2Real, *mut fmi2Real,
    ) -> fmi2Status;
    set_real_input_derivatives: "fmi2SetRealInputDerivatives" => unsafe extern "C" fn(
        fmi2Component, Vr, usize, *const fmi2Integer, *const fmi2Real,
    ) -> fmi2Status;
    get_real_output_derivatives: "fmi2GetRealOutputDerivatives" => unsafe extern "C" fn(
        fmi2Component, Vr, usize, *const fmi2Integer, *mut fmi2Real,
    ) -> fmi2Status;
    do_step: "fmi2DoStep" => unsafe extern "C" fn(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean) -> fmi2Status;
    cancel_step: "fmi2CancelStep" => unsafe extern "C" fn(fmi2Component) -> fmi2Status;
    get_status: "fmi2GetStatus" => unsafe extern "C" fn(fmi2Component, fmi2StatusKind, *mut fmi2Status) -> fmi2Status;
    get_real_status: "fmi2GetRealStatus" =>
        unsafe extern "C" fn(fmi2Component, fmi2StatusKind, *mut fmi2Real) -> fmi2Status;
    get_integer_status: "fmi2GetIntegerStatus" =>
        unsafe extern "C" fn(fmi2Component, fmi2StatusKind, *mut fmi2Integer) -> fmi2Status;
    get_boolean_status: "fmi2GetBooleanStatus" =>
        unsafe extern "C" fn(fmi2Component, fmi2StatusKind, *mut fmi2Boolean) -> fmi2Status;
    get_string_status: "fmi2GetStringStatus" =>
        unsafe extern "C" fn(fmi2Component, fmi2StatusKind, *mut fmi2String) -> fmi2Status;
}

/// target/<profile>/examples/libcounter.so, found from the test binary in
/// target/<profile>/deps/.
pub fn library_path() -> PathBuf {
    let exe = std::env::current_exe().expect("current_exe");
    let profile_dir = exe
        .parent()
        .and_then(|deps| deps.parent())
        .expect("target/<profile>/deps/<test>");
    profile_dir
        .join("examples")
        .join(libloading::library_filename("counter"))
}

impl Fmu {
    pub fn load() -> Fmu {
        let path = library_path();
        // SAFETY: loading the counter example runs no initialisers with
        // preconditions.
        let lib = unsafe { Library::new(&path) }
            .unwrap_or_else(|e| panic!("cannot load {} ({e}); run `cargo test`", path.display()));
        Fmu::from_library(lib)
    }

    /// Instantiates with the collecting logger; `c` may be NULL.
    pub fn instantiate_with(
        &self,
        name: Option<&str>,
        fmu_type: fmi2Type,
        guid: Option<&str>,
        resources: Option<&str>,
        logging_on: bool,
    ) -> Inst<'_> {
        let log = Box::<Collector>::default();
        let name_c = name.map(|n| CString::new(n).unwrap());
        let guid_c = guid.map(|g| CString::new(g).unwrap());
        let res_c = resources.map(|r| CString::new(r).unwrap());
        let ptr = |s: &Option<CString>| s.as_ref().map_or(std::ptr::null(), |s| s.as_ptr());
        // The layer copies the callbacks: this struct dies right after the call.
        let mut callbacks = fmi2CallbackFunctions {
            logger: collecting_logger(),
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: &*log as *const Collector as *mut c_void,
        };
        // SAFETY: valid strings and callbacks for the duration of the call.
        let c = unsafe {
            (self.instantiate)(
                ptr(&name_c),
                fmu_type,
                ptr(&guid_c),
                ptr(&res_c),
                &callbacks,
                fmi2False,
                if logging_on { fmi2True } else { fmi2False },
            )
        };
        callbacks.logger = None;
        callbacks.componentEnvironment = std::ptr::null_mut();
        std::hint::black_box(&callbacks);
        Inst { fmu: self, c, log }
    }

    pub fn instantiate(&self, name: &str) -> Inst<'_> {
        let inst = self.instantiate_with(Some(name), fmi2CoSimulation, Some(GUID), None, false);
        assert!(
            !inst.c.is_null(),
            "instantiate failed: {:?}",
            inst.records()
        );
        inst
    }

    pub fn types_platform(&self) -> String {
        // SAFETY: returns a static string.
        unsafe { string((self.get_types_platform)()) }
    }

    pub fn version(&self) -> String {
        // SAFETY: returns a static string.
        unsafe { string((self.get_version)()) }
    }
}

/// An instance and its log; freed on drop unless already freed.
pub struct Inst<'a> {
    pub fmu: &'a Fmu,
    pub c: fmi2Component,
    pub log: Box<Collector>,
}

impl Drop for Inst<'_> {
    fn drop(&mut self) {
        self.free();
    }
}

// The tests call the FMU through these wrappers; each passes valid buffers
// of the stated lengths (or deliberately NULL pointers, which the layer
// checks).
impl Inst<'_> {
    pub fn free(&mut self) {
        if !self.c.is_null() {
            // SAFETY: a live component, freed once.
            unsafe { (self.fmu.free_instance)(self.c) };
            self.c = std::ptr::null_mut();
        }
    }

    pub fn records(&self) -> Vec<Record> {
        self.log.records.lock().unwrap().clone()
    }

    pub fn clear_log(&self) {
        self.log.records.lock().unwrap().clear();
    }

    /// Whether a logged message (printf-rendered) contains `needle`.
    pub fn logged(&self, needle: &str) -> bool {
        self.records().iter().any(|r| r.text().contains(needle))
    }

    pub fn setup(&self, start: f64) -> fmi2Status {
        // SAFETY: see the impl comment.
        unsafe { (self.fmu.setup_experiment)(self.c, fmi2False, 0.0, start, fmi2False, 0.0) }
    }
    pub fn enter_init(&self) -> fmi2Status {
        // SAFETY: see the impl comment.
        unsafe { (self.fmu.enter_initialization_mode)(self.c) }
    }
    pub fn exit_init(&self) -> fmi2Status {
        // SAFETY: see the impl comment.
        unsafe { (self.fmu.exit_initialization_mode)(self.c) }
    }
    pub fn step(&self, t: f64, h: f64) -> fmi2Status {
        // SAFETY: see the impl comment.
        unsafe { (self.fmu.do_step)(self.c, t, h, fmi2True) }
    }
    pub fn terminate(&self) -> fmi2Status {
        // SAFETY: see the impl comment.
        unsafe { (self.fmu.terminate)(self.c) }
    }
    pub fn reset(&self) -> fmi2Status {
        // SAFETY: see the impl comment.
        unsafe { (self.fmu.reset)(self.c) }
    }
    pub fn cancel_step(&self) -> fmi2Status {
        // SAFETY: see the impl comment.
        unsafe { (self.fmu.cancel_step)(self.c) }
    }

    pub fn set_debug_logging(&self, on: bool, categories: &[&str]) -> fmi2Status {
        let owned: Vec<CString> = categories
            .iter()
            .map(|c| CString::new(*c).unwrap())
            .collect();
        let ptrs: Vec<fmi2String> = owned.iter().map(|c| c.as_ptr()).collect();
        let p = if ptrs.is_empty() {
            std::ptr::null()
        } else {
            ptrs.as_ptr()
        };
        // SAFETY: see the impl comment.
        unsafe { (self.fmu.set_debug_logging)(self.c, on as fmi2Boolean, ptrs.len(), p) }
    }

    pub fn get_reals(&self, vrs: &[u32]) -> (fmi2Status, Vec<f64>) {
        let mut v = vec![f64::NAN; vrs.len()];
        // SAFETY: see the impl comment.
        let s = unsafe { (self.fmu.get_real)(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr()) };
        (s, v)
    }
    pub fn real(&self, vr: u32) -> f64 {
        let (s, v) = self.get_reals(&[vr]);
        assert_eq!(s, fmi2OK, "fmi2GetReal({vr}): {:?}", self.records());
        v[0]
    }
    pub fn set_reals(&self, vrs: &[u32], vals: &[f64]) -> fmi2Status {
        assert_eq!(vrs.len(), vals.len());
        // SAFETY: see the impl comment.
        unsafe { (self.fmu.set_real)(self.c, vrs.as_ptr(), vrs.len(), vals.as_ptr()) }
    }
    pub fn get_integers(&self, vrs: &[u32]) -> (fmi2Status, Vec<i32>) {
        let mut v = vec![i32::MIN; vrs.len()];
        // SAFETY: see the impl comment.
        let s = unsafe { (self.fmu.get_integer)(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr()) };
        (s, v)
    }
    pub fn set_integers(&self, vrs: &[u32], vals: &[i32]) -> fmi2Status {
        // SAFETY: see the impl comment.
        unsafe { (self.fmu.set_integer)(self.c, vrs.as_ptr(), vrs.len(), vals.as_ptr()) }
    }
    pub fn get_booleans(&self, vrs: &[u32]) -> (fmi2Status, Vec<fmi2Boolean>) {
        let mut v = vec![-1; vrs.len()];
        // SAFETY: see the impl comment.
        let s = unsafe { (self.fmu.get_boolean)(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr()) };
        (s, v)
    }
    pub fn set_booleans(&self, vrs: &[u32], vals: &[fmi2Boolean]) -> fmi2Status {
        // SAFETY: see the impl comment.
        unsafe { (self.fmu.set_boolean)(self.c, vrs.as_ptr(), vrs.len(), vals.as_ptr()) }
    }
    pub fn get_strings(&self, vrs: &[u32]) -> (fmi2Status, Vec<String>) {
        let mut v = vec![std::ptr::null(); vrs.len()];
        // SAFETY: see the impl comment; the strings are read before the next
        // call on the instance.
        unsafe {
            let s = (self.fmu.get_string)(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr());
            (s, v.iter().map(|p| string(*p)).collect())
        }
    }
    pub fn set_strings(&self, vrs: &[u32], vals: &[&str]) -> fmi2Status {
        let owned: Vec<CString> = vals.iter().map(|c| CString::new(*c).unwrap()).collect();
        let ptrs: Vec<fmi2String> = owned.iter().map(|c| c.as_ptr()).collect();
        // SAFETY: see the impl comment.
        unsafe { (self.fmu.set_string)(self.c, vrs.as_ptr(), vrs.len(), ptrs.as_ptr()) }
    }

    pub fn get_state(&self, state: &mut fmi2FMUstate) -> fmi2Status {
        // SAFETY: see the impl comment.
        unsafe { (self.fmu.get_fmu_state)(self.c, state) }
    }
    pub fn set_state(&self, state: fmi2FMUstate) -> fmi2Status {
        // SAFETY: see the impl comment.
        unsafe { (self.fmu.set_fmu_state)(self.c, state) }
    }
    pub fn free_state(&self, state: &mut fmi2FMUstate) -> fmi2Status {
        // SAFETY: see the impl comment.
        unsafe { (self.fmu.free_fmu_state)(self.c, state) }
    }
    pub fn serialize(&self, state: fmi2FMUstate) -> (fmi2Status, Vec<u8>) {
        let mut size = 0usize;
        // SAFETY: see the impl comment.
        unsafe {
            let s = (self.fmu.serialized_fmu_state_size)(self.c, state, &mut size);
            if s != fmi2OK {
                return (s, Vec::new());
            }
            let mut buf = vec![0u8; size];
            let s = (self.fmu.serialize_fmu_state)(
                self.c,
                state,
                buf.as_mut_ptr() as *mut fmi2Byte,
                size,
            );
            (s, buf)
        }
    }
    pub fn deserialize(&self, blob: &[u8], state: &mut fmi2FMUstate) -> fmi2Status {
        // SAFETY: see the impl comment.
        unsafe {
            (self.fmu.de_serialize_fmu_state)(
                self.c,
                blob.as_ptr() as *const fmi2Byte,
                blob.len(),
                state,
            )
        }
    }

    pub fn real_status(&self, kind: fmi2StatusKind) -> (fmi2Status, f64) {
        let mut v = f64::NAN;
        // SAFETY: see the impl comment.
        let s = unsafe { (self.fmu.get_real_status)(self.c, kind, &mut v) };
        (s, v)
    }
    pub fn boolean_status(&self, kind: fmi2StatusKind) -> (fmi2Status, fmi2Boolean) {
        let mut v = -1;
        // SAFETY: see the impl comment.
        let s = unsafe { (self.fmu.get_boolean_status)(self.c, kind, &mut v) };
        (s, v)
    }

    /// Setup at `start`, tau, initial x, enter and exit initialization.
    pub fn init(&self, start: f64, tau: f64, x0: f64) {
        assert_eq!(self.setup(start), fmi2OK);
        assert_eq!(self.enter_init(), fmi2OK);
        assert_eq!(self.set_reals(&[TAU, X], &[tau, x0]), fmi2OK);
        assert_eq!(self.exit_init(), fmi2OK, "{:?}", self.records());
    }

    /// `n` steps of `h` from `t0` with input `u`; x after each step, as bits.
    pub fn run(&self, t0: f64, h: f64, n: usize, u: f64) -> Vec<u64> {
        assert_eq!(self.set_reals(&[U], &[u]), fmi2OK);
        (0..n)
            .map(|i| {
                let t = t0 + i as f64 * h;
                assert_eq!(self.step(t, h), fmi2OK, "step {i}: {:?}", self.records());
                self.real(X).to_bits()
            })
            .collect()
    }
}
