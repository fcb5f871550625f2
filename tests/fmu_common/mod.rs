//! A minimal FMI 2.0 Co-Simulation importer for the MpsCrack integration
//! tests: loads the built cdylib (target/<profile>/libmpscrack.so or
//! target/<profile>/deps/libmpscrack.so, next to the test binary in
//! target/<profile>/deps/) with libloading and calls its 34 functions the
//! way an importer does, through the C ABI only. The tests never link the
//! `mpscrack` rlib, so every call goes through the exported symbols.
//!
//! `cargo test --test NAME` builds the cdylib with the lib target; after a
//! change to src/ or fmi-export/ a plain `cargo build` keeps it fresh.
//!
//! The logger callback: stable Rust cannot define a C-variadic function, so
//! `collect` is an ordinary `extern "C"` function of the five fixed
//! arguments, transmuted to the variadic `fmi2CallbackLogger` type (as in
//! fmi-export/tests/common). That is sound on the C ABIs this runs on
//! (x86-64 System V, AArch64 AAPCS): fixed arguments are passed identically
//! to variadic and non-variadic callees, and `collect` never reads variadic
//! arguments; the layer escapes '%' so the message has no conversions.
//! Messages reach the test's [`Collector`] through componentEnvironment,
//! never through a global.
#![allow(dead_code)]

use std::ffi::{CStr, CString};
use std::os::raw::{c_char, c_void};
use std::path::PathBuf;
use std::sync::{Mutex, OnceLock};

pub use fmi_export::ffi::*;
use libloading::Library;
pub use model_description::vr;

/// The resource location passed to fmi2Instantiate (the tests use no
/// resource files; the directory need not exist).
pub const RESOURCES: &str = "file:///tmp/mpscrack-fmu-tests/resources";

/// The small scene of these tests: l0 = 1 mm gives 51 x 101 particles.
pub const SPACING: f64 = 1e-3;
pub const PARTICLES: i32 = 51 * 101;

/// Every Real output, in the order of [`Outputs`].
pub const OUTPUTS: [u32; 7] = [
    vr::PROBE_U1,
    vr::PROBE_U3,
    vr::PROBE2_U1,
    vr::PROBE2_U3,
    vr::CRACK_OPENING,
    vr::CRACK_CONTACT_RATIO,
    vr::DRIVE_U3,
];
pub const OUTPUT_NAMES: [&str; 7] = [
    "probe.u1",
    "probe.u3",
    "probe2.u1",
    "probe2.u3",
    "crack.opening",
    "crack.contactRatio",
    "drive.u3",
];
pub type Outputs = [f64; 7];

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

/// Collects messages; reached through componentEnvironment.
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

/// A logger callback of the five fixed arguments.
pub type Fixed =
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
    as_logger(collect)
}

/// A fixed-arguments logger as an `fmi2CallbackLogger` (see the module
/// docs: sound when `f` never reads variadic arguments).
pub fn as_logger(f: Fixed) -> fmi2CallbackLogger {
    // SAFETY: see the module documentation.
    Some(unsafe { std::mem::transmute::<Fixed, Variadic>(f) })
}

macro_rules! fmu_functions {
    ($($field:ident : $sym:literal => $ty:ty;)*) => {
        /// The loaded library and its 34 functions.
        pub struct Fmu {
            _lib: Library,
            $(pub $field: $ty,)*
        }

        impl Fmu {
            fn from_library(lib: Library) -> Fmu {
                // SAFETY: the symbols are the FMI 2.0 functions of MpsCrack
                // with exactly these C signatures (fmi2FunctionTypes.h); the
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

/// The cdylib: the newer of target/<profile>/deps/libmpscrack.so (what
/// `cargo test` rebuilds with the lib target) and
/// target/<profile>/libmpscrack.so (what `cargo build` uplifts), found from
/// the test binary in target/<profile>/deps/.
pub fn library_path() -> PathBuf {
    let exe = std::env::current_exe().expect("current_exe");
    let deps = exe.parent().expect("target/<profile>/deps/<test>");
    let profile = deps.parent().expect("target/<profile>/deps");
    let name = libloading::library_filename("mpscrack");
    let modified = |p: &PathBuf| std::fs::metadata(p).and_then(|m| m.modified()).ok();
    [deps.join(&name), profile.join(&name)]
        .into_iter()
        .filter(|p| p.exists())
        .max_by_key(modified)
        .unwrap_or_else(|| {
            panic!(
                "no {} in {} or {}; run `cargo build`",
                name.to_string_lossy(),
                profile.display(),
                deps.display()
            )
        })
}

/// The library, loaded once per test process (every test and thread shares
/// it, as importers do).
pub fn fmu() -> &'static Fmu {
    static FMU: OnceLock<Fmu> = OnceLock::new();
    FMU.get_or_init(|| {
        let path = library_path();
        // SAFETY: loading MpsCrack runs no initialisers with preconditions.
        let lib = unsafe { Library::new(&path) }
            .unwrap_or_else(|e| panic!("cannot load {} ({e})", path.display()));
        Fmu::from_library(lib)
    })
}

pub fn guid() -> &'static str {
    model_description::guid()
}

/// How to call fmi2Instantiate.
pub struct InstantiateArgs<'a> {
    pub name: Option<&'a str>,
    pub fmu_type: fmi2Type,
    pub guid: Option<&'a str>,
    pub resources: Option<&'a str>,
    pub logger: bool,
    pub logging_on: bool,
}

impl Default for InstantiateArgs<'_> {
    fn default() -> Self {
        InstantiateArgs {
            name: Some("mps"),
            fmu_type: fmi2CoSimulation,
            guid: Some(guid()),
            resources: Some(RESOURCES),
            logger: true,
            logging_on: false,
        }
    }
}

/// An instance and its log; freed on drop unless already freed.
pub struct Inst {
    pub c: fmi2Component,
    pub log: Box<Collector>,
}

// SAFETY: FMI 2.0 allows an instance to be used from any thread as long as
// calls on it are not concurrent; `Inst` methods take `&self`, but an
// `Inst` is only ever used by one thread at a time in these tests (it is
// moved, never shared, across threads: it is not `Sync`).
unsafe impl Send for Inst {}

impl Drop for Inst {
    fn drop(&mut self) {
        self.free();
    }
}

/// fmi2Instantiate with `args`; the component may be NULL.
pub fn instantiate_with(args: InstantiateArgs<'_>) -> Inst {
    let log = Box::<Collector>::default();
    let cs = |s: Option<&str>| s.map(|s| CString::new(s).unwrap());
    let (name_c, guid_c, res_c) = (cs(args.name), cs(args.guid), cs(args.resources));
    let ptr = |s: &Option<CString>| s.as_ref().map_or(std::ptr::null(), |s| s.as_ptr());
    // The layer copies the callbacks: this struct dies right after the call.
    let callbacks = fmi2CallbackFunctions {
        logger: if args.logger {
            collecting_logger()
        } else {
            None
        },
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: &*log as *const Collector as *mut c_void,
    };
    // SAFETY: valid strings and callbacks for the duration of the call.
    let c = unsafe {
        (fmu().instantiate)(
            ptr(&name_c),
            args.fmu_type,
            ptr(&guid_c),
            ptr(&res_c),
            &callbacks,
            fmi2False,
            if args.logging_on { fmi2True } else { fmi2False },
        )
    };
    Inst { c, log }
}

/// A Co-Simulation instance with the collecting logger (must succeed).
pub fn instantiate(name: &str) -> Inst {
    let inst = instantiate_with(InstantiateArgs {
        name: Some(name),
        ..Default::default()
    });
    assert!(!inst.c.is_null(), "fmi2Instantiate: {:?}", inst.records());
    inst
}

/// The parameters of an experiment, set in initialization mode.
#[derive(Clone, Debug)]
pub struct Setup {
    pub stop: f64,
    pub reals: Vec<(u32, f64)>,
    pub integers: Vec<(u32, i32)>,
    pub booleans: Vec<(u32, bool)>,
}

impl Setup {
    /// No parameter set: the start values of the model description.
    pub fn none() -> Setup {
        Setup {
            stop: model_description::DEFAULT_STOP_TIME,
            reals: vec![],
            integers: vec![],
            booleans: vec![],
        }
    }
    /// l0 = 1 mm, with the crack, probe A moved up to x3 = 90 mm (10 mm
    /// below the driven top face, reached after ~3 us) so short runs see
    /// the wave there too; stop time `stop`.
    pub fn small(stop: f64) -> Setup {
        Setup {
            stop,
            reals: vec![(vr::MESH_SPACING, SPACING), (vr::PROBE_X3, 0.09)],
            integers: vec![],
            booleans: vec![(vr::CRACK_ENABLED, true)],
        }
    }
    pub fn real(mut self, r: u32, x: f64) -> Setup {
        self.reals.retain(|(v, _)| *v != r);
        self.reals.push((r, x));
        self
    }
    pub fn integer(mut self, r: u32, i: i32) -> Setup {
        self.integers.retain(|(v, _)| *v != r);
        self.integers.push((r, i));
        self
    }
    pub fn boolean(mut self, r: u32, b: bool) -> Setup {
        self.booleans.retain(|(v, _)| *v != r);
        self.booleans.push((r, b));
        self
    }
}

/// A size field of /proc/self/status ("VmRSS", "VmHWM", ...) [bytes].
pub fn proc_status_bytes(field: &str) -> usize {
    let status = std::fs::read_to_string("/proc/self/status").expect("/proc/self/status");
    let line = status
        .lines()
        .find(|l| l.strip_prefix(field).is_some_and(|r| r.starts_with(':')))
        .unwrap_or_else(|| panic!("{field} line"));
    let kb: usize = line
        .split_whitespace()
        .nth(1)
        .and_then(|x| x.parse().ok())
        .unwrap_or_else(|| panic!("{field} value"));
    kb * 1024
}

/// Whether `s` is fmi2OK or fmi2Warning.
pub fn ok_or_warning(s: fmi2Status) -> bool {
    s == fmi2OK || s == fmi2Warning
}

// The tests call the FMU through these wrappers; each passes valid buffers
// of the stated lengths (or deliberately NULL pointers with the lengths the
// layer checks them against).
impl Inst {
    pub fn free(&mut self) {
        if !self.c.is_null() {
            // SAFETY: a live component, freed once.
            unsafe { (fmu().free_instance)(self.c) };
            self.c = std::ptr::null_mut();
        }
    }

    pub fn records(&self) -> Vec<Record> {
        self.log.records.lock().unwrap().clone()
    }

    pub fn clear_log(&self) {
        self.log.records.lock().unwrap().clear();
    }

    /// Whether a logged message (printf-rendered) contains every needle.
    pub fn logged(&self, needles: &[&str]) -> bool {
        self.records()
            .iter()
            .any(|r| needles.iter().all(|n| r.text().contains(n)))
    }

    /// Whether an error (status fmi2Error, category logStatusError) with
    /// every needle was logged.
    pub fn logged_error(&self, needles: &[&str]) -> bool {
        self.records().iter().any(|r| {
            r.status == fmi2Error
                && r.category == "logStatusError"
                && needles.iter().all(|n| r.text().contains(n))
        })
    }

    pub fn setup_experiment(&self, start: f64, stop: Option<f64>) -> fmi2Status {
        self.setup_experiment_with(None, start, stop)
    }
    /// fmi2SetupExperiment with a tolerance (toleranceDefined) or without.
    pub fn setup_experiment_with(
        &self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> fmi2Status {
        // SAFETY: see the impl comment.
        unsafe {
            (fmu().setup_experiment)(
                self.c,
                tolerance.is_some() as fmi2Boolean,
                tolerance.unwrap_or(0.0),
                start,
                stop.is_some() as fmi2Boolean,
                stop.unwrap_or(0.0),
            )
        }
    }
    pub fn enter_init(&self) -> fmi2Status {
        // SAFETY: see the impl comment.
        unsafe { (fmu().enter_initialization_mode)(self.c) }
    }
    pub fn exit_init(&self) -> fmi2Status {
        // SAFETY: see the impl comment.
        unsafe { (fmu().exit_initialization_mode)(self.c) }
    }
    pub fn step(&self, t: f64, h: f64) -> fmi2Status {
        // SAFETY: see the impl comment.
        unsafe { (fmu().do_step)(self.c, t, h, fmi2True) }
    }
    pub fn terminate(&self) -> fmi2Status {
        // SAFETY: see the impl comment.
        unsafe { (fmu().terminate)(self.c) }
    }
    pub fn reset(&self) -> fmi2Status {
        // SAFETY: see the impl comment.
        unsafe { (fmu().reset)(self.c) }
    }
    pub fn cancel_step(&self) -> fmi2Status {
        // SAFETY: see the impl comment.
        unsafe { (fmu().cancel_step)(self.c) }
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
        unsafe { (fmu().set_debug_logging)(self.c, on as fmi2Boolean, ptrs.len(), p) }
    }

    pub fn get_strings(&self, vrs: &[u32]) -> (fmi2Status, Vec<String>) {
        let mut v = vec![std::ptr::null(); vrs.len()];
        // SAFETY: see the impl comment; the strings are copied before the
        // next call on the instance.
        unsafe {
            let s = (fmu().get_string)(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr());
            (s, v.iter().map(|p| string(*p)).collect())
        }
    }
    pub fn set_strings(&self, vrs: &[u32], vals: &[&str]) -> fmi2Status {
        assert_eq!(vrs.len(), vals.len());
        let owned: Vec<CString> = vals.iter().map(|c| CString::new(*c).unwrap()).collect();
        let ptrs: Vec<fmi2String> = owned.iter().map(|c| c.as_ptr()).collect();
        // SAFETY: see the impl comment.
        unsafe { (fmu().set_string)(self.c, vrs.as_ptr(), vrs.len(), ptrs.as_ptr()) }
    }

    pub fn get_reals(&self, vrs: &[u32]) -> (fmi2Status, Vec<f64>) {
        let mut v = vec![f64::NAN; vrs.len()];
        // SAFETY: see the impl comment.
        let s = unsafe { (fmu().get_real)(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr()) };
        (s, v)
    }
    pub fn real(&self, r: u32) -> f64 {
        let (s, v) = self.get_reals(&[r]);
        assert_eq!(s, fmi2OK, "fmi2GetReal({r}): {:?}", self.records());
        v[0]
    }
    pub fn set_reals(&self, vrs: &[u32], vals: &[f64]) -> fmi2Status {
        assert_eq!(vrs.len(), vals.len());
        // SAFETY: see the impl comment.
        unsafe { (fmu().set_real)(self.c, vrs.as_ptr(), vrs.len(), vals.as_ptr()) }
    }
    pub fn get_integers(&self, vrs: &[u32]) -> (fmi2Status, Vec<i32>) {
        let mut v = vec![i32::MIN; vrs.len()];
        // SAFETY: see the impl comment.
        let s = unsafe { (fmu().get_integer)(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr()) };
        (s, v)
    }
    pub fn set_integers(&self, vrs: &[u32], vals: &[i32]) -> fmi2Status {
        assert_eq!(vrs.len(), vals.len());
        // SAFETY: see the impl comment.
        unsafe { (fmu().set_integer)(self.c, vrs.as_ptr(), vrs.len(), vals.as_ptr()) }
    }
    pub fn get_booleans(&self, vrs: &[u32]) -> (fmi2Status, Vec<fmi2Boolean>) {
        let mut v = vec![-1; vrs.len()];
        // SAFETY: see the impl comment.
        let s = unsafe { (fmu().get_boolean)(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr()) };
        (s, v)
    }
    pub fn set_booleans(&self, vrs: &[u32], vals: &[fmi2Boolean]) -> fmi2Status {
        assert_eq!(vrs.len(), vals.len());
        // SAFETY: see the impl comment.
        unsafe { (fmu().set_boolean)(self.c, vrs.as_ptr(), vrs.len(), vals.as_ptr()) }
    }
    pub fn set_input_derivatives(&self, vrs: &[u32], orders: &[i32], vals: &[f64]) -> fmi2Status {
        assert!(vrs.len() == orders.len() && vrs.len() == vals.len());
        // SAFETY: see the impl comment.
        unsafe {
            (fmu().set_real_input_derivatives)(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                orders.as_ptr(),
                vals.as_ptr(),
            )
        }
    }

    pub fn get_state(&self, state: &mut fmi2FMUstate) -> fmi2Status {
        // SAFETY: see the impl comment.
        unsafe { (fmu().get_fmu_state)(self.c, state) }
    }
    pub fn set_state(&self, state: fmi2FMUstate) -> fmi2Status {
        // SAFETY: see the impl comment.
        unsafe { (fmu().set_fmu_state)(self.c, state) }
    }
    pub fn free_state(&self, state: &mut fmi2FMUstate) -> fmi2Status {
        // SAFETY: see the impl comment.
        unsafe { (fmu().free_fmu_state)(self.c, state) }
    }
    pub fn serialize(&self, state: fmi2FMUstate) -> (fmi2Status, Vec<u8>) {
        let mut size = 0usize;
        // SAFETY: see the impl comment.
        unsafe {
            let s = (fmu().serialized_fmu_state_size)(self.c, state, &mut size);
            if s != fmi2OK {
                return (s, Vec::new());
            }
            let mut buf = vec![0u8; size];
            let s =
                (fmu().serialize_fmu_state)(self.c, state, buf.as_mut_ptr() as *mut fmi2Byte, size);
            (s, buf)
        }
    }
    pub fn deserialize(&self, blob: &[u8], state: &mut fmi2FMUstate) -> fmi2Status {
        // SAFETY: see the impl comment.
        unsafe {
            (fmu().de_serialize_fmu_state)(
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
        let s = unsafe { (fmu().get_real_status)(self.c, kind, &mut v) };
        (s, v)
    }
    pub fn boolean_status(&self, kind: fmi2StatusKind) -> (fmi2Status, fmi2Boolean) {
        let mut v = -1;
        // SAFETY: see the impl comment.
        let s = unsafe { (fmu().get_boolean_status)(self.c, kind, &mut v) };
        (s, v)
    }
    pub fn status(&self, kind: fmi2StatusKind) -> (fmi2Status, fmi2Status) {
        let mut v = -1;
        // SAFETY: see the impl comment.
        let s = unsafe { (fmu().get_status)(self.c, kind, &mut v) };
        (s, v)
    }

    /// Every Real output.
    pub fn outputs(&self) -> Outputs {
        let (s, v) = self.get_reals(&OUTPUTS);
        assert_eq!(s, fmi2OK, "fmi2GetReal(outputs): {:?}", self.records());
        v.try_into().unwrap()
    }

    /// Sets the parameters of `setup` (in the current state), asserting OK.
    pub fn set_parameters(&self, setup: &Setup) {
        for &(r, x) in &setup.reals {
            assert_eq!(
                self.set_reals(&[r], &[x]),
                fmi2OK,
                "vr {r} = {x}: {:?}",
                self.records()
            );
        }
        for &(r, i) in &setup.integers {
            assert_eq!(
                self.set_integers(&[r], &[i]),
                fmi2OK,
                "vr {r} = {i}: {:?}",
                self.records()
            );
        }
        for &(r, b) in &setup.booleans {
            let b = if b { fmi2True } else { fmi2False };
            assert_eq!(
                self.set_booleans(&[r], &[b]),
                fmi2OK,
                "vr {r}: {:?}",
                self.records()
            );
        }
    }

    /// setupExperiment(0, stop), enterInit, the parameters, exitInit
    /// (fmi2OK: advice such as l0 = 1 mm being coarse is logged, not a
    /// warning status).
    pub fn init(&self, setup: &Setup) {
        assert_eq!(self.setup_experiment(0.0, Some(setup.stop)), fmi2OK);
        assert_eq!(self.enter_init(), fmi2OK);
        self.set_parameters(setup);
        let s = self.exit_init();
        assert_eq!(s, fmi2OK, "exitInit: {:?}", self.records());
    }

    /// `n` steps of `h` from the communication point `t0`; the time
    /// advances as t += h (as an importer's master does), and the outputs
    /// after each step are returned with their times.
    pub fn run(&self, t0: f64, h: f64, n: usize) -> Vec<(f64, Outputs)> {
        let mut t = t0;
        (0..n)
            .map(|i| {
                let s = self.step(t, h);
                assert_eq!(s, fmi2OK, "step {i} at t = {t:e}: {:?}", self.records());
                t += h;
                (t, self.outputs())
            })
            .collect()
    }
}

/// Asserts two runs are equal bit for bit (NaN-safe, -0 vs 0 distinct).
pub fn assert_bitwise(a: &[(f64, Outputs)], b: &[(f64, Outputs)], what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: lengths");
    for (k, ((ta, oa), (tb, ob))) in a.iter().zip(b).enumerate() {
        assert_eq!(ta.to_bits(), tb.to_bits(), "{what}: time of step {k}");
        for j in 0..7 {
            assert_eq!(
                oa[j].to_bits(),
                ob[j].to_bits(),
                "{what}: {} at step {k} (t = {ta:e}): {:e} vs {:e}",
                OUTPUT_NAMES[j],
                oa[j],
                ob[j]
            );
        }
    }
}
