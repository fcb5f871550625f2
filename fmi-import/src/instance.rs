//! An instance (fmi2Component) and the calls on it, each returning the raw
//! `fmi2Status`.

use std::ffi::{CString, NulError};

use fmi_export::ffi::*;

use crate::logger::{calloc_cb, free_cb};
use crate::{c_string, collecting_logger, Api, Collector, Echo, Record};

/// How to call fmi2Instantiate.
pub struct Instantiate<'s> {
    pub name: Option<&'s str>,
    pub fmu_type: fmi2Type,
    pub guid: Option<&'s str>,
    pub resources: Option<&'s str>,
    /// The collecting logger as the logger callback (else NULL).
    pub logger: bool,
    pub visible: bool,
    pub logging_on: bool,
    /// calloc and free as allocateMemory and freeMemory (else NULL).
    pub memory: bool,
    /// Where to forward each message, from fmi2Instantiate's own on.
    pub echo: Option<Echo>,
    /// Overwrites the callbacks struct (logger and componentEnvironment
    /// NULL) as soon as fmi2Instantiate returns: a check that the FMU
    /// copied it, as the export layer does.
    pub scrub_callbacks: bool,
}

impl Default for Instantiate<'_> {
    /// A co-simulation instance with the collecting logger; no name, GUID
    /// or resources (NULL), not visible, logging off.
    fn default() -> Self {
        Instantiate {
            name: None,
            fmu_type: fmi2CoSimulation,
            guid: None,
            resources: None,
            logger: true,
            visible: false,
            logging_on: false,
            memory: false,
            echo: None,
            scrub_callbacks: false,
        }
    }
}

/// One instance and its log; fmi2FreeInstance on drop unless already
/// freed (`c` is NULL when fmi2Instantiate refused).
///
/// Every method passes buffers of the lengths it states (value and value
/// reference slices of equal length, asserted); a test that wants a NULL or
/// a wrong length calls the function pointer of [`Api`] itself.
pub struct Instance<'a> {
    pub api: &'a Api,
    pub c: fmi2Component,
    /// The callbacks' componentEnvironment: dropped only after the
    /// component is freed.
    pub log: Box<Collector>,
    callbacks: Box<fmi2CallbackFunctions>,
}

// SAFETY: FMI 2.0 allows an instance to be used from any thread as long as
// calls on it are not concurrent; `Instance` is not `Sync`, so a thread that
// has it is the only one calling it.
unsafe impl Send for Instance<'_> {}

impl Drop for Instance<'_> {
    fn drop(&mut self) {
        self.free();
    }
}

fn c_strings(items: &[&str]) -> Vec<CString> {
    items
        .iter()
        .map(|s| CString::new(*s).expect("no NUL byte in a test's string"))
        .collect()
}

impl<'a> Instance<'a> {
    /// fmi2Instantiate with `args`; the component may be NULL. Fails only if
    /// a string holds a NUL byte.
    pub fn new(api: &'a Api, args: Instantiate<'_>) -> Result<Instance<'a>, NulError> {
        let cs = |s: Option<&str>| s.map(CString::new).transpose();
        let (name, guid, res) = (cs(args.name)?, cs(args.guid)?, cs(args.resources)?);
        let ptr = |s: &Option<CString>| s.as_ref().map_or(std::ptr::null(), |s| s.as_ptr());
        let log = Box::<Collector>::default();
        log.set_echo(args.echo);
        let mut callbacks = Box::new(fmi2CallbackFunctions {
            logger: if args.logger {
                collecting_logger()
            } else {
                None
            },
            allocateMemory: if args.memory { Some(calloc_cb) } else { None },
            freeMemory: if args.memory { Some(free_cb) } else { None },
            stepFinished: None,
            componentEnvironment: log.environment(),
        });
        let b = |x: bool| if x { fmi2True } else { fmi2False };
        // SAFETY: every string is NUL-terminated or NULL and outlives the
        // call; the callbacks and the collector they point to are boxed and
        // kept in the Instance, which frees the component before them.
        let c = unsafe {
            (api.instantiate)(
                ptr(&name),
                args.fmu_type,
                ptr(&guid),
                ptr(&res),
                &*callbacks,
                b(args.visible),
                b(args.logging_on),
            )
        };
        if args.scrub_callbacks {
            callbacks.logger = None;
            callbacks.componentEnvironment = std::ptr::null_mut();
            std::hint::black_box(&callbacks);
        }
        Ok(Instance {
            api,
            c,
            log,
            callbacks,
        })
    }

    /// An instance whose component is NULL, never instantiated: every call
    /// on it checks that the FMU refuses a NULL component.
    pub fn null(api: &'a Api) -> Instance<'a> {
        Instance {
            api,
            c: std::ptr::null_mut(),
            log: Box::default(),
            callbacks: Box::new(fmi2CallbackFunctions {
                logger: None,
                allocateMemory: None,
                freeMemory: None,
                stepFinished: None,
                componentEnvironment: std::ptr::null_mut(),
            }),
        }
    }

    /// fmi2FreeInstance, once.
    pub fn free(&mut self) {
        if !self.c.is_null() {
            // SAFETY: a live component of this library, freed once; the
            // callbacks it uses are still alive.
            unsafe { (self.api.free_instance)(self.c) };
            self.c = std::ptr::null_mut();
            std::hint::black_box(&self.callbacks);
        }
    }

    /// Every message logged so far.
    pub fn records(&self) -> Vec<Record> {
        self.log.records()
    }

    pub fn clear_log(&self) {
        self.log.clear();
    }
}

// The calls: `self.c` is this library's component (or NULL, which the FMU
// refuses), and each buffer has the length passed with it. A state pointer
// is passed on as given: the export layer checks it against its registry of
// live states and refuses an unknown one without reading it (the tests pass
// freed and foreign ones on purpose), so the calls taking one are safe
// functions for the FMUs of this workspace.
#[allow(clippy::not_unsafe_ptr_arg_deref)]
impl Instance<'_> {
    /// fmi2SetupExperiment without a tolerance.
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
            (self.api.setup_experiment)(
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
        unsafe { (self.api.enter_initialization_mode)(self.c) }
    }
    pub fn exit_init(&self) -> fmi2Status {
        // SAFETY: see the impl comment.
        unsafe { (self.api.exit_initialization_mode)(self.c) }
    }
    /// fmi2DoStep from `t` by `h` (noSetFMUStatePriorToCurrentPoint = true).
    pub fn step(&self, t: f64, h: f64) -> fmi2Status {
        // SAFETY: see the impl comment.
        unsafe { (self.api.do_step)(self.c, t, h, fmi2True) }
    }
    pub fn terminate(&self) -> fmi2Status {
        // SAFETY: see the impl comment.
        unsafe { (self.api.terminate)(self.c) }
    }
    pub fn reset(&self) -> fmi2Status {
        // SAFETY: see the impl comment.
        unsafe { (self.api.reset)(self.c) }
    }
    pub fn cancel_step(&self) -> fmi2Status {
        // SAFETY: see the impl comment.
        unsafe { (self.api.cancel_step)(self.c) }
    }

    /// fmi2SetDebugLogging; no categories (NULL) means all of them.
    pub fn set_debug_logging(&self, on: bool, categories: &[&str]) -> fmi2Status {
        let owned = c_strings(categories);
        let ptrs: Vec<fmi2String> = owned.iter().map(|c| c.as_ptr()).collect();
        let p = if ptrs.is_empty() {
            std::ptr::null()
        } else {
            ptrs.as_ptr()
        };
        // SAFETY: see the impl comment.
        unsafe { (self.api.set_debug_logging)(self.c, on as fmi2Boolean, ptrs.len(), p) }
    }

    /// fmi2GetReal into `out` (as long as `vrs`).
    pub fn get_reals_into(&self, vrs: &[u32], out: &mut [f64]) -> fmi2Status {
        assert_eq!(vrs.len(), out.len(), "one output per value reference");
        // SAFETY: see the impl comment.
        unsafe { (self.api.get_real)(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) }
    }
    pub fn get_reals(&self, vrs: &[u32]) -> (fmi2Status, Vec<f64>) {
        let mut v = vec![f64::NAN; vrs.len()];
        (self.get_reals_into(vrs, &mut v), v)
    }
    pub fn set_reals(&self, vrs: &[u32], vals: &[f64]) -> fmi2Status {
        assert_eq!(vrs.len(), vals.len());
        // SAFETY: see the impl comment.
        unsafe { (self.api.set_real)(self.c, vrs.as_ptr(), vrs.len(), vals.as_ptr()) }
    }
    pub fn get_integers(&self, vrs: &[u32]) -> (fmi2Status, Vec<i32>) {
        let mut v = vec![i32::MIN; vrs.len()];
        // SAFETY: see the impl comment.
        let s = unsafe { (self.api.get_integer)(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr()) };
        (s, v)
    }
    pub fn set_integers(&self, vrs: &[u32], vals: &[i32]) -> fmi2Status {
        assert_eq!(vrs.len(), vals.len());
        // SAFETY: see the impl comment.
        unsafe { (self.api.set_integer)(self.c, vrs.as_ptr(), vrs.len(), vals.as_ptr()) }
    }
    pub fn get_booleans(&self, vrs: &[u32]) -> (fmi2Status, Vec<fmi2Boolean>) {
        let mut v = vec![-1; vrs.len()];
        // SAFETY: see the impl comment.
        let s = unsafe { (self.api.get_boolean)(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr()) };
        (s, v)
    }
    pub fn set_booleans(&self, vrs: &[u32], vals: &[fmi2Boolean]) -> fmi2Status {
        assert_eq!(vrs.len(), vals.len());
        // SAFETY: see the impl comment.
        unsafe { (self.api.set_boolean)(self.c, vrs.as_ptr(), vrs.len(), vals.as_ptr()) }
    }
    /// fmi2GetString; the strings are copied before the next call.
    pub fn get_strings(&self, vrs: &[u32]) -> (fmi2Status, Vec<String>) {
        let mut v = vec![std::ptr::null(); vrs.len()];
        // SAFETY: see the impl comment; the FMU's strings are NULL or
        // NUL-terminated and valid until the next call on the instance.
        unsafe {
            let s = (self.api.get_string)(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr());
            (s, v.iter().map(|p| c_string(*p)).collect())
        }
    }
    pub fn set_strings(&self, vrs: &[u32], vals: &[&str]) -> fmi2Status {
        assert_eq!(vrs.len(), vals.len());
        let owned = c_strings(vals);
        let ptrs: Vec<fmi2String> = owned.iter().map(|c| c.as_ptr()).collect();
        // SAFETY: see the impl comment.
        unsafe { (self.api.set_string)(self.c, vrs.as_ptr(), vrs.len(), ptrs.as_ptr()) }
    }

    /// fmi2SetRealInputDerivatives.
    pub fn set_input_derivatives(&self, vrs: &[u32], orders: &[i32], vals: &[f64]) -> fmi2Status {
        assert!(vrs.len() == orders.len() && vrs.len() == vals.len());
        // SAFETY: see the impl comment.
        unsafe {
            (self.api.set_real_input_derivatives)(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                orders.as_ptr(),
                vals.as_ptr(),
            )
        }
    }
    /// fmi2GetRealOutputDerivatives.
    pub fn get_output_derivatives(&self, vrs: &[u32], orders: &[i32]) -> (fmi2Status, Vec<f64>) {
        assert_eq!(vrs.len(), orders.len());
        let mut v = vec![f64::NAN; vrs.len()];
        // SAFETY: see the impl comment.
        let s = unsafe {
            (self.api.get_real_output_derivatives)(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                orders.as_ptr(),
                v.as_mut_ptr(),
            )
        };
        (s, v)
    }

    pub fn get_state(&self, state: &mut fmi2FMUstate) -> fmi2Status {
        // SAFETY: see the impl comment.
        unsafe { (self.api.get_fmu_state)(self.c, state) }
    }
    pub fn set_state(&self, state: fmi2FMUstate) -> fmi2Status {
        // SAFETY: see the impl comment; the FMU checks the state pointer.
        unsafe { (self.api.set_fmu_state)(self.c, state) }
    }
    pub fn free_state(&self, state: &mut fmi2FMUstate) -> fmi2Status {
        // SAFETY: see the impl comment.
        unsafe { (self.api.free_fmu_state)(self.c, state) }
    }
    /// fmi2SerializedFMUstateSize, then fmi2SerializeFMUstate into a buffer
    /// of that size (empty if the first call fails).
    pub fn serialize(&self, state: fmi2FMUstate) -> (fmi2Status, Vec<u8>) {
        let mut size = 0usize;
        // SAFETY: see the impl comment.
        unsafe {
            let s = (self.api.serialized_fmu_state_size)(self.c, state, &mut size);
            if s != fmi2OK {
                return (s, Vec::new());
            }
            let mut buf = vec![0u8; size];
            let s = (self.api.serialize_fmu_state)(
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
            (self.api.de_serialize_fmu_state)(
                self.c,
                blob.as_ptr() as *const fmi2Byte,
                blob.len(),
                state,
            )
        }
    }

    /// fmi2GetFMUstate into a new state and that state serialized, both
    /// asserted fmi2OK (the message shows the log).
    #[track_caller]
    pub fn save_serialized(&self) -> (fmi2FMUstate, Vec<u8>) {
        let mut state: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(self.get_state(&mut state), fmi2OK, "{:?}", self.records());
        let (s, blob) = self.serialize(state);
        assert_eq!(s, fmi2OK, "{:?}", self.records());
        (state, blob)
    }

    /// fmi2DeSerializeFMUstate of `blob` into a new state, asserting
    /// fmi2OK (the message shows the log): for a blob the caller's FMU
    /// wrote and must take back.
    #[track_caller]
    pub fn deserialize_new(&self, blob: &[u8]) -> fmi2FMUstate {
        let mut state: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(
            self.deserialize(blob, &mut state),
            fmi2OK,
            "{:?}",
            self.records()
        );
        state
    }

    /// fmi2GetStatus.
    pub fn status(&self, kind: fmi2StatusKind) -> (fmi2Status, fmi2Status) {
        let mut v = -1;
        // SAFETY: see the impl comment.
        let s = unsafe { (self.api.get_status)(self.c, kind, &mut v) };
        (s, v)
    }
    pub fn real_status(&self, kind: fmi2StatusKind) -> (fmi2Status, f64) {
        let mut v = f64::NAN;
        // SAFETY: see the impl comment.
        let s = unsafe { (self.api.get_real_status)(self.c, kind, &mut v) };
        (s, v)
    }
    pub fn integer_status(&self, kind: fmi2StatusKind) -> (fmi2Status, i32) {
        let mut v = i32::MIN;
        // SAFETY: see the impl comment.
        let s = unsafe { (self.api.get_integer_status)(self.c, kind, &mut v) };
        (s, v)
    }
    pub fn boolean_status(&self, kind: fmi2StatusKind) -> (fmi2Status, fmi2Boolean) {
        let mut v = -1;
        // SAFETY: see the impl comment.
        let s = unsafe { (self.api.get_boolean_status)(self.c, kind, &mut v) };
        (s, v)
    }
}
