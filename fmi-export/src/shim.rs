//! One generic function per FMI 2.0 common and co-simulation function.
//!
//! Each takes exactly the C arguments of its `fmi2XxxTYPE` in
//! fmi2FunctionTypes.h, so an exported `#[no_mangle]` shim is one line:
//!
//! ```ignore
//! #[no_mangle]
//! pub unsafe extern "C" fn fmi2DoStep(c: fmi2Component, t: fmi2Real, h: fmi2Real,
//!                                     no_prior: fmi2Boolean) -> fmi2Status {
//!     unsafe { fmi_export::shim::fmi2_do_step::<MyModel>(c, t, h, no_prior) }
//! }
//! ```
//!
//! Every body runs inside one panic guard; see the crate documentation for
//! the state and error policy.
//!
//! # Safety
//!
//! The common contract of every `unsafe fn` here is the FMI 2.0 one:
//! - `c` is NULL or a component returned by [`fmi2_instantiate`] for the same
//!   `M`, not yet passed to [`fmi2_free_instance`], and not used by another
//!   thread during the call;
//! - every non-NULL pointer points to as many valid, initialised elements as
//!   its length argument says (one for a single out-parameter), and strings
//!   are NUL-terminated;
//! - an `fmi2FMUstate` is NULL or one this FMU created and has not freed.
//!
//! NULL pointers (with a non-zero length), unknown enum values and
//! non-finite times are detected and refused with fmi2Error; a component or
//! state pointer that is not NULL but was never produced by the layer is
//! detected on a best-effort basis only.

use std::any::Any;
use std::ffi::CString;
use std::os::raw::c_char;
use std::panic::{catch_unwind, AssertUnwindSafe};

use crate::ffi::*;
use crate::instance::{Instance, SavedState, STATE_TAG};
use crate::logger::{
    status_to_c, LogSink, Logger, LAYER_LOG_CATEGORIES, LOG_ALL, LOG_EVENTS, LOG_STATUS_ERROR,
    LOG_STATUS_FATAL, LOG_STATUS_WARNING,
};
use crate::model::{Fmi2Model, InstanceInfo, Log, ModelError, Phase, Status, ValueRef};
use crate::ptr::{
    c_str, enter_instance, instance_mut, leave_instance, out_ref, out_slice, register_instance,
    register_state, saved_state_mut, slice_or_empty, unregister_instance, unregister_state,
};
use crate::resource::decode_resource_location;
use crate::serial;
use crate::state::{phase_code, phase_from_code, Func, LayerState};

// ---------------------------------------------------------------------------
// The guard
// ---------------------------------------------------------------------------

/// The text of a panic payload.
fn panic_text(payload: &(dyn Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_owned()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "(non-string panic payload)".to_owned()
    }
}

/// Drops a panic payload without letting a panicking destructor escape.
fn discard_payload(payload: Box<dyn Any + Send>) {
    if let Err(again) = catch_unwind(AssertUnwindSafe(move || drop(payload))) {
        std::mem::forget(again);
    }
}

fn fatal_message(f: Func, text: &str) -> String {
    format!(
        "{}: panic: {text}; the instance is unusable, only fmi2FreeInstance is allowed",
        f.name()
    )
}

/// Reports a panic through a sink (when there is one), never unwinding.
fn report_panic(sink: Option<&LogSink>, f: Func, payload: Box<dyn Any + Send>) {
    let text = panic_text(&*payload);
    discard_payload(payload);
    if let Some(sink) = sink {
        let _ = catch_unwind(AssertUnwindSafe(|| {
            sink.emit(Status::Fatal, LOG_STATUS_FATAL, &fatal_message(f, &text))
        }));
    }
}

/// Runs `body` on the instance behind `c` inside the panic guard, after the
/// NULL check and the call-sequence check. The result is at least
/// fmi2Warning when a warning was logged during the call. A panic makes the
/// instance Fatal and returns fmi2Fatal.
///
/// # Safety
/// See the module documentation.
unsafe fn guarded<M: Fmi2Model>(
    c: fmi2Component,
    f: Func,
    body: impl FnOnce(&mut Instance<M>) -> Status,
) -> fmi2Status {
    // A pointer that is not a live instance is refused before anything is
    // read; so is a call on an instance whose call is still running (a
    // logger callback calling back into the FMU), which could not even be
    // logged without aliasing the running call's instance.
    if !enter_instance::<M>(c) {
        return fmi2Error;
    }
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: `c` is a live instance of `M`, marked busy above, so this
        // is the only reference to it.
        let Some(inst) = (unsafe { instance_mut::<M>(c) }) else {
            return Status::Error;
        };
        if !f.allows(inst.state) {
            return inst.illegal(f);
        }
        inst.logger.begin_call();
        let status = body(inst).max(inst.logger.call_floor());
        inst.last_status = status;
        status
    }));
    leave_instance::<M>(c);
    match result {
        Ok(status) => status_to_c(status),
        Err(payload) => {
            let text = panic_text(&*payload);
            discard_payload(payload);
            let _ = catch_unwind(AssertUnwindSafe(|| {
                // SAFETY: as above; the body's borrow of the instance ended
                // when the panic unwound out of the closure.
                if let Some(inst) = unsafe { instance_mut::<M>(c) } {
                    inst.enter(LayerState::Fatal);
                    inst.last_status = Status::Fatal;
                    inst.logger
                        .log(Status::Fatal, LOG_STATUS_FATAL, &fatal_message(f, &text));
                }
            }));
            fmi2Fatal
        }
    }
}

/// The instance name used when fmi2Instantiate got none.
const UNNAMED_INSTANCE: &std::ffi::CStr = crate::ffi::c_string(b"?\0");

fn trace<M: Fmi2Model>(inst: &Instance<M>, message: impl FnOnce() -> String) {
    inst.logger.log_with(Status::Ok, LOG_ALL, message);
}

fn event<M: Fmi2Model>(inst: &Instance<M>, message: impl FnOnce() -> String) {
    inst.logger.log_with(Status::Ok, LOG_EVENTS, message);
}

fn truth(b: fmi2Boolean) -> bool {
    b != fmi2False
}

// ---------------------------------------------------------------------------
// Common functions
// ---------------------------------------------------------------------------

/// fmi2GetTypesPlatform: `"default"`, a static string.
pub fn fmi2_get_types_platform() -> *const c_char {
    fmi2TypesPlatform.as_ptr()
}

/// fmi2GetVersion: `"2.0"`, a static string.
pub fn fmi2_get_version() -> *const c_char {
    fmi2Version.as_ptr()
}

/// fmi2SetDebugLogging.
///
/// # Safety
/// See the module documentation.
pub unsafe fn fmi2_set_debug_logging<M: Fmi2Model>(
    c: fmi2Component,
    logging_on: fmi2Boolean,
    n_categories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    let f = Func::SetDebugLogging;
    let body = |inst: &mut Instance<M>| {
        // SAFETY: `categories` holds `n_categories` strings (contract).
        let Some(list) = (unsafe { slice_or_empty(categories, n_categories) }) else {
            return inst.arg_error(
                f,
                format!("categories is NULL, nCategories = {n_categories}"),
            );
        };
        let mut names = Vec::with_capacity(list.len());
        for (i, p) in list.iter().enumerate() {
            // SAFETY: each element is NULL or a NUL-terminated string.
            let Some(name) = (unsafe { c_str(p) }) else {
                return inst.arg_error(f, format!("categories[{i}] is NULL"));
            };
            let Ok(name) = name.to_str() else {
                return inst.arg_error(f, format!("categories[{i}] is not UTF-8"));
            };
            names.push(name);
        }
        match inst.logger.set_debug_logging(truth(logging_on), &names) {
            Ok(()) => Status::Ok,
            Err(unknown) => inst.arg_error(
                f,
                format!(
                    "unknown log category \"{unknown}\" (known: {})",
                    M::LOG_CATEGORIES.join(", ")
                ),
            ),
        }
    };
    // SAFETY: module contract.
    unsafe { guarded::<M>(c, f, body) }
}

/// fmi2Instantiate: NULL on any error (logged when a logger was given) and
/// on a panic.
///
/// # Safety
/// See the module documentation; `functions` is NULL or points to a valid
/// `fmi2CallbackFunctions` (copied here, so it may be freed afterwards).
pub unsafe fn fmi2_instantiate<M: Fmi2Model>(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    fmu_guid: fmi2String,
    fmu_resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    let mut sink: Option<LogSink> = None;
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: forwarded from this function's contract.
        unsafe {
            instantiate::<M>(
                &mut sink,
                instance_name,
                fmu_type,
                fmu_guid,
                fmu_resource_location,
                functions,
                visible,
                logging_on,
            )
        }
    }));
    match result {
        Ok(c) => c,
        Err(payload) => {
            report_panic(sink.as_ref(), Func::Instantiate, payload);
            std::ptr::null_mut()
        }
    }
}

/// The body of [`fmi2_instantiate`]; `sink` is filled in as soon as there is
/// somewhere to log to, so that a panic can be reported.
#[allow(clippy::too_many_arguments)]
unsafe fn instantiate<M: Fmi2Model>(
    sink: &mut Option<LogSink>,
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    fmu_guid: fmi2String,
    fmu_resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    let null = std::ptr::null_mut();
    let f = Func::Instantiate;
    if functions.is_null() {
        return null;
    }
    // SAFETY: non-NULL and, by the contract, a valid struct; it is copied.
    let callbacks: fmi2CallbackFunctions = unsafe { functions.read() };
    let error = |sink: &LogSink, message: String| {
        sink.emit(
            Status::Error,
            LOG_STATUS_ERROR,
            &format!("{}: {message}", f.name()),
        );
    };

    // SAFETY: NULL or a NUL-terminated string (contract).
    let name = unsafe { c_str(instance_name) }.filter(|n| !n.is_empty());
    let Some(name) = name else {
        let anonymous = LogSink::new(
            callbacks.logger,
            callbacks.componentEnvironment,
            CString::from(UNNAMED_INSTANCE),
        );
        error(&anonymous, "instanceName is NULL or empty".into());
        return null;
    };
    let s = sink.insert(LogSink::new(
        callbacks.logger,
        callbacks.componentEnvironment,
        name.to_owned(),
    ));

    if fmu_type != fmi2CoSimulation {
        let what = if fmu_type == fmi2ModelExchange {
            "fmi2ModelExchange".to_owned()
        } else {
            format!("unknown fmuType {fmu_type}")
        };
        error(
            s,
            format!("{what} is not supported; this FMU is Co-Simulation only"),
        );
        return null;
    }
    // SAFETY: NULL or a NUL-terminated string (contract).
    let guid = unsafe { c_str(fmu_guid) };
    match guid.map(|g| g.to_bytes()) {
        None => {
            error(s, "fmuGUID is NULL".into());
            return null;
        }
        Some(g) if g != M::guid().as_bytes() => {
            error(
                s,
                format!(
                    "GUID mismatch: the FMU is {} but fmuGUID is {}",
                    M::guid(),
                    String::from_utf8_lossy(g)
                ),
            );
            return null;
        }
        Some(_) => {}
    }
    if cfg!(debug_assertions) {
        let missing: Vec<&str> = LAYER_LOG_CATEGORIES
            .iter()
            .copied()
            .filter(|c| !M::LOG_CATEGORIES.contains(c))
            .collect();
        if !missing.is_empty() {
            error(
                s,
                format!(
                    "{}::LOG_CATEGORIES lacks the layer's categories {missing:?} (checked in debug builds)",
                    M::MODEL_IDENTIFIER
                ),
            );
            return null;
        }
    }

    let logger = Logger::new(s.clone(), M::LOG_CATEGORIES, truth(logging_on));
    logger.log_with(Status::Ok, LOG_ALL, || {
        format!("{}: instanceName {:?}", f.name(), name.to_string_lossy())
    });
    let warn = |message: String| {
        logger.log(
            Status::Warning,
            LOG_STATUS_WARNING,
            &format!("{}: {message}", f.name()),
        );
    };
    // SAFETY: NULL or a NUL-terminated string (contract).
    let resource_dir = match unsafe { c_str(fmu_resource_location) }.map(|r| r.to_str()) {
        None => None,
        Some(Err(_)) => {
            warn("fmuResourceLocation is not UTF-8; no resource directory".into());
            None
        }
        Some(Ok(uri)) => decode_resource_location(uri).unwrap_or_else(|why| {
            warn(format!(
                "fmuResourceLocation not usable ({why}); no resource directory"
            ));
            None
        }),
    };
    let info = InstanceInfo {
        instance_name: name.to_string_lossy().into_owned(),
        resource_dir,
        logging_on: truth(logging_on),
    };
    let model = match M::instantiate(&info, &logger) {
        Ok(m) => m,
        Err(e) => {
            let status = e.status.max(Status::Error);
            logger.log(status, e.category, &format!("{}: {}", f.name(), e.message));
            return null;
        }
    };
    let inst = Instance::new(model, logger, truth(visible));
    event(&inst, || {
        format!("{}: instantiated {}", f.name(), M::MODEL_IDENTIFIER)
    });
    let c = Box::into_raw(Box::new(inst)) as fmi2Component;
    register_instance::<M>(c);
    c
}

/// fmi2FreeInstance: NULL is ignored; allowed in every state, Fatal too.
///
/// # Safety
/// See the module documentation; `c` must not be used afterwards.
pub unsafe fn fmi2_free_instance<M: Fmi2Model>(c: fmi2Component) {
    let mut sink: Option<LogSink> = None;
    let result = catch_unwind(AssertUnwindSafe(|| {
        // A call still running on it (a callback freeing its own instance)
        // keeps it alive: refused like any re-entry.
        if !enter_instance::<M>(c) {
            return;
        }
        // SAFETY: `c` is a live instance of `M`, marked busy above.
        let Some(inst) = (unsafe { instance_mut::<M>(c) }) else {
            return;
        };
        event(inst, || Func::FreeInstance.name().to_owned());
        sink = Some(inst.logger.sink().clone());
        inst.tag = 0;
        // Out of the registry first: from here on no call can reach it.
        let states = unregister_instance::<M>(c).unwrap_or_default();
        for p in states {
            // SAFETY: each came from `Box::into_raw` in `store` and was
            // registered to this instance; removed from the registry above,
            // so it is freed exactly once and never read again.
            drop(unsafe { Box::from_raw(p as *mut SavedState<M>) });
        }
        // SAFETY: `c` came from `Box::into_raw` in `instantiate` and is out
        // of the registry, so it is freed once. `inst` is not used after
        // this point.
        drop(unsafe { Box::from_raw(c as *mut Instance<M>) });
    }));
    if let Err(payload) = result {
        report_panic(sink.as_ref(), Func::FreeInstance, payload);
    }
}

/// fmi2SetupExperiment.
///
/// # Safety
/// See the module documentation.
pub unsafe fn fmi2_setup_experiment<M: Fmi2Model>(
    c: fmi2Component,
    tolerance_defined: fmi2Boolean,
    tolerance: fmi2Real,
    start_time: fmi2Real,
    stop_time_defined: fmi2Boolean,
    stop_time: fmi2Real,
) -> fmi2Status {
    let f = Func::SetupExperiment;
    let body = |inst: &mut Instance<M>| {
        let tolerance = truth(tolerance_defined).then_some(tolerance);
        let stop_time = truth(stop_time_defined).then_some(stop_time);
        if !start_time.is_finite() {
            return inst.arg_error(f, format!("startTime {start_time} is not finite"));
        }
        if let Some(t) = tolerance.filter(|t| !t.is_finite()) {
            return inst.arg_error(f, format!("tolerance {t} is not finite"));
        }
        if let Some(t) = stop_time.filter(|t| !t.is_finite()) {
            return inst.arg_error(f, format!("stopTime {t} is not finite"));
        }
        trace(inst, || {
            format!(
                "{}: tolerance {tolerance:?}, startTime {start_time}, stopTime {stop_time:?}",
                f.name()
            )
        });
        let r = inst
            .model
            .setup_experiment(tolerance, start_time, stop_time, &inst.logger);
        inst.lifecycle(f, r, LayerState::Instantiated)
    };
    // SAFETY: module contract.
    unsafe { guarded::<M>(c, f, body) }
}

/// fmi2EnterInitializationMode.
///
/// # Safety
/// See the module documentation.
pub unsafe fn fmi2_enter_initialization_mode<M: Fmi2Model>(c: fmi2Component) -> fmi2Status {
    let f = Func::EnterInitializationMode;
    let body = |inst: &mut Instance<M>| {
        event(inst, || f.name().to_owned());
        let r = inst.model.enter_initialization_mode(&inst.logger);
        inst.lifecycle(f, r, LayerState::InitializationMode)
    };
    // SAFETY: module contract.
    unsafe { guarded::<M>(c, f, body) }
}

/// fmi2ExitInitializationMode.
///
/// # Safety
/// See the module documentation.
pub unsafe fn fmi2_exit_initialization_mode<M: Fmi2Model>(c: fmi2Component) -> fmi2Status {
    let f = Func::ExitInitializationMode;
    let body = |inst: &mut Instance<M>| {
        event(inst, || f.name().to_owned());
        let r = inst.model.exit_initialization_mode(&inst.logger);
        inst.lifecycle(f, r, LayerState::StepComplete)
    };
    // SAFETY: module contract.
    unsafe { guarded::<M>(c, f, body) }
}

/// fmi2Terminate.
///
/// # Safety
/// See the module documentation.
pub unsafe fn fmi2_terminate<M: Fmi2Model>(c: fmi2Component) -> fmi2Status {
    let f = Func::Terminate;
    let body = |inst: &mut Instance<M>| {
        event(inst, || f.name().to_owned());
        let r = inst.model.terminate(&inst.logger);
        inst.lifecycle(f, r, LayerState::Terminated)
    };
    // SAFETY: module contract.
    unsafe { guarded::<M>(c, f, body) }
}

/// fmi2Reset: back to Instantiated, from any state but Fatal.
///
/// # Safety
/// See the module documentation.
pub unsafe fn fmi2_reset<M: Fmi2Model>(c: fmi2Component) -> fmi2Status {
    let f = Func::Reset;
    let body = |inst: &mut Instance<M>| {
        event(inst, || format!("{} (from state {})", f.name(), inst.state));
        inst.strings.clear();
        let r = inst.model.reset(&inst.logger);
        inst.lifecycle(f, r, LayerState::Instantiated)
    };
    // SAFETY: module contract.
    unsafe { guarded::<M>(c, f, body) }
}

// ---------------------------------------------------------------------------
// Getters and setters
// ---------------------------------------------------------------------------

/// The shared body of the numeric getters.
///
/// # Safety
/// See the module documentation.
unsafe fn get_values<M: Fmi2Model, T: Copy, C: Copy>(
    c: fmi2Component,
    f: Func,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut C,
    get: impl Fn(&M, ValueRef, Phase) -> Result<T, ModelError>,
    to_c: impl Fn(T) -> C,
) -> fmi2Status {
    let body = |inst: &mut Instance<M>| {
        // SAFETY: `vr` and `value` hold `nvr` elements (contract).
        let (Some(vrs), Some(mut out)) = (unsafe { slice_or_empty(vr, nvr) }, unsafe {
            out_slice(value, nvr)
        }) else {
            return inst.arg_error(f, format!("vr[] or value[] is NULL, nvr = {nvr}"));
        };
        let phase = inst.phase_now();
        let mut status = Status::Ok;
        for (i, r) in vrs.iter().enumerate() {
            match get(&inst.model, r, phase) {
                Ok(v) => out.set(i, to_c(v)),
                Err(e) => {
                    status = status.max(inst.value_error(f, &e, false));
                    if Instance::<M>::stops(status) {
                        return status;
                    }
                }
            }
        }
        status
    };
    // SAFETY: module contract.
    unsafe { guarded::<M>(c, f, body) }
}

/// fmi2GetReal.
///
/// # Safety
/// See the module documentation.
pub unsafe fn fmi2_get_real<M: Fmi2Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: module contract.
    unsafe { get_values::<M, f64, fmi2Real>(c, Func::GetReal, vr, nvr, value, M::get_real, |v| v) }
}

/// fmi2GetInteger.
///
/// # Safety
/// See the module documentation.
pub unsafe fn fmi2_get_integer<M: Fmi2Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    // SAFETY: module contract.
    unsafe {
        get_values::<M, i32, fmi2Integer>(
            c,
            Func::GetInteger,
            vr,
            nvr,
            value,
            M::get_integer,
            |v| v,
        )
    }
}

/// fmi2GetBoolean.
///
/// # Safety
/// See the module documentation.
pub unsafe fn fmi2_get_boolean<M: Fmi2Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: module contract.
    unsafe {
        get_values::<M, bool, fmi2Boolean>(
            c,
            Func::GetBoolean,
            vr,
            nvr,
            value,
            M::get_boolean,
            |v| {
                if v {
                    fmi2True
                } else {
                    fmi2False
                }
            },
        )
    }
}

/// fmi2GetString: the returned pointers stay valid until the next
/// fmi2GetString (or fmi2Reset, fmi2FreeInstance) on the instance.
///
/// # Safety
/// See the module documentation.
pub unsafe fn fmi2_get_string<M: Fmi2Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    let f = Func::GetString;
    let body = |inst: &mut Instance<M>| {
        // SAFETY: `vr` and `value` hold `nvr` elements (contract).
        let (Some(vrs), Some(mut out)) = (unsafe { slice_or_empty(vr, nvr) }, unsafe {
            out_slice(value, nvr)
        }) else {
            return inst.arg_error(f, format!("vr[] or value[] is NULL, nvr = {nvr}"));
        };
        let phase = inst.phase_now();
        inst.strings.clear();
        let mut status = Status::Ok;
        for (i, r) in vrs.iter().enumerate() {
            let got = inst.model.get_string(r, phase).and_then(|s| {
                CString::new(s).map_err(|_| {
                    ModelError::error(
                        LOG_STATUS_ERROR,
                        format!("the value of {r} contains a NUL byte"),
                    )
                })
            });
            match got {
                Ok(s) => {
                    // The CString's heap buffer does not move when the
                    // Vec holding it grows.
                    out.set(i, s.as_ptr());
                    inst.strings.push(s);
                }
                Err(e) => {
                    status = status.max(inst.value_error(f, &e, false));
                    if Instance::<M>::stops(status) {
                        return status;
                    }
                }
            }
        }
        status
    };
    // SAFETY: module contract.
    unsafe { guarded::<M>(c, f, body) }
}

/// The shared body of the setters: arguments are checked first; then the
/// values are handed over one by one, stopping at the first one refused
/// (those before it stay set).
///
/// # Safety
/// See the module documentation.
unsafe fn set_values<M: Fmi2Model, C: Copy, T>(
    c: fmi2Component,
    f: Func,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const C,
    from_c: impl Fn(C) -> Result<T, String>,
    mut set: impl FnMut(&mut M, ValueRef, T, Phase, &dyn Log) -> Result<(), ModelError>,
) -> fmi2Status {
    let body = |inst: &mut Instance<M>| {
        // SAFETY: `vr` and `value` hold `nvr` elements (contract).
        let (Some(vrs), Some(vals)) = (unsafe { slice_or_empty(vr, nvr) }, unsafe {
            slice_or_empty(value, nvr)
        }) else {
            return inst.arg_error(f, format!("vr[] or value[] is NULL, nvr = {nvr}"));
        };
        let mut converted = Vec::with_capacity(nvr);
        for (i, v) in vals.iter().enumerate() {
            match from_c(v) {
                Ok(v) => converted.push(v),
                Err(why) => return inst.arg_error(f, format!("value[{i}] {why}")),
            }
        }
        let phase = inst.phase_now();
        let mut status = Status::Ok;
        for (r, v) in vrs.iter().zip(converted) {
            if let Err(e) = set(&mut inst.model, r, v, phase, &inst.logger) {
                status = status.max(inst.value_error(f, &e, true));
                if Instance::<M>::stops(status) {
                    return status;
                }
            }
        }
        status
    };
    // SAFETY: module contract.
    unsafe { guarded::<M>(c, f, body) }
}

/// fmi2SetReal.
///
/// # Safety
/// See the module documentation.
pub unsafe fn fmi2_set_real<M: Fmi2Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    // SAFETY: module contract.
    unsafe { set_values::<M, fmi2Real, f64>(c, Func::SetReal, vr, nvr, value, Ok, M::set_real) }
}

/// fmi2SetInteger.
///
/// # Safety
/// See the module documentation.
pub unsafe fn fmi2_set_integer<M: Fmi2Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    // SAFETY: module contract.
    unsafe {
        set_values::<M, fmi2Integer, i32>(c, Func::SetInteger, vr, nvr, value, Ok, M::set_integer)
    }
}

/// fmi2SetBoolean.
///
/// # Safety
/// See the module documentation.
pub unsafe fn fmi2_set_boolean<M: Fmi2Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    // SAFETY: module contract.
    unsafe {
        set_values::<M, fmi2Boolean, bool>(
            c,
            Func::SetBoolean,
            vr,
            nvr,
            value,
            |b| Ok(truth(b)),
            M::set_boolean,
        )
    }
}

/// fmi2SetString: NULL or non-UTF-8 strings are refused before anything is
/// set.
///
/// # Safety
/// See the module documentation.
pub unsafe fn fmi2_set_string<M: Fmi2Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    let to_str = |p: fmi2String| {
        // SAFETY: each element is NULL or a NUL-terminated string that lives
        // across the call (contract).
        let s = unsafe { c_str(p) }.ok_or("is NULL")?;
        s.to_str().map_err(|_| "is not UTF-8".to_owned())
    };
    // SAFETY: module contract.
    unsafe {
        set_values::<M, fmi2String, &str>(
            c,
            Func::SetString,
            vr,
            nvr,
            value,
            to_str,
            |m, r, v, p, l| m.set_string(r, v, p, l),
        )
    }
}

// ---------------------------------------------------------------------------
// FMU states
// ---------------------------------------------------------------------------

fn save<M: Fmi2Model>(inst: &Instance<M>) -> SavedState<M> {
    SavedState {
        tag: STATE_TAG,
        state: inst.state,
        phase: inst.phase,
        model: inst.model.get_state(),
    }
}

/// Stores `saved` in `*slot`: a new allocation when `*slot` is NULL, else
/// over the existing state, which must be one of this FMU's.
///
/// # Safety
/// `slot` points to one readable and writable `fmi2FMUstate` (contract).
unsafe fn store<M: Fmi2Model>(
    inst: &Instance<M>,
    f: Func,
    slot: *mut fmi2FMUstate,
    saved: SavedState<M>,
) -> Status {
    // SAFETY: forwarded from the caller.
    let Some(mut slot) = (unsafe { out_ref(slot) }) else {
        return inst.arg_error(f, "FMUstate is NULL");
    };
    let existing = slot.get(0);
    if existing.is_null() {
        let p = Box::into_raw(Box::new(saved)) as fmi2FMUstate;
        // Owned by this instance: freed with it unless freed before.
        register_state::<M>(p, inst as *const Instance<M> as usize);
        slot.set(0, p);
        return Status::Ok;
    }
    // SAFETY: a non-NULL `*FMUstate` is one of this FMU's states (contract).
    match unsafe { saved_state_mut::<M>(existing) } {
        Some(old) => {
            *old = saved;
            Status::Ok
        }
        None => inst.arg_error(f, "*FMUstate is neither NULL nor a state of this FMU"),
    }
}

/// fmi2GetFMUstate: a new state if `*FMUstate` is NULL, else the existing
/// one is overwritten.
///
/// # Safety
/// See the module documentation.
pub unsafe fn fmi2_get_fmu_state<M: Fmi2Model>(
    c: fmi2Component,
    fmu_state: *mut fmi2FMUstate,
) -> fmi2Status {
    let f = Func::GetFMUstate;
    let body = |inst: &mut Instance<M>| {
        let saved = save(inst);
        // SAFETY: `fmu_state` is NULL or one in/out state pointer.
        unsafe { store(inst, f, fmu_state, saved) }
    };
    // SAFETY: module contract.
    unsafe { guarded::<M>(c, f, body) }
}

/// fmi2SetFMUstate: restores the model and the layer's state machine as
/// they were when the state was saved.
///
/// # Safety
/// See the module documentation.
pub unsafe fn fmi2_set_fmu_state<M: Fmi2Model>(
    c: fmi2Component,
    fmu_state: fmi2FMUstate,
) -> fmi2Status {
    let f = Func::SetFMUstate;
    let body = |inst: &mut Instance<M>| {
        // SAFETY: NULL or one of this FMU's states (contract).
        let Some(saved) = (unsafe { saved_state_mut::<M>(fmu_state) }) else {
            return inst.arg_error(f, "FMUstate is NULL or not a state of this FMU");
        };
        let r = inst.model.set_state(&saved.model);
        let status = inst.lifecycle(f, r, saved.state);
        if status <= Status::Warning {
            inst.phase = saved.phase;
        }
        status
    };
    // SAFETY: module contract.
    unsafe { guarded::<M>(c, f, body) }
}

/// fmi2FreeFMUstate: NULL and `*FMUstate == NULL` are accepted; sets
/// `*FMUstate = NULL`.
///
/// # Safety
/// See the module documentation.
pub unsafe fn fmi2_free_fmu_state<M: Fmi2Model>(
    c: fmi2Component,
    fmu_state: *mut fmi2FMUstate,
) -> fmi2Status {
    let f = Func::FreeFMUstate;
    let body = |inst: &mut Instance<M>| {
        // SAFETY: NULL or one in/out state pointer (contract).
        let Some(mut slot) = (unsafe { out_ref(fmu_state) }) else {
            return Status::Ok;
        };
        let p = slot.get(0);
        if p.is_null() {
            return Status::Ok;
        }
        // SAFETY: one of this FMU's states (contract).
        let Some(saved) = (unsafe { saved_state_mut::<M>(p) }) else {
            return inst.arg_error(f, "*FMUstate is not a state of this FMU");
        };
        saved.tag = 0;
        unregister_state::<M>(p);
        // SAFETY: `p` came from `Box::into_raw` in `store`; it is out of the
        // registry and the importer's pointer is set to NULL, so it is freed
        // once. `saved` is not used after this point.
        drop(unsafe { Box::from_raw(p as *mut SavedState<M>) });
        slot.set(0, std::ptr::null_mut());
        Status::Ok
    };
    // SAFETY: module contract.
    unsafe { guarded::<M>(c, f, body) }
}

fn serialize<M: Fmi2Model>(saved: &SavedState<M>) -> Vec<u8> {
    serial::frame(
        M::guid(),
        saved.state.code(),
        phase_code(saved.phase),
        &M::serialize_state(&saved.model),
    )
}

/// fmi2SerializedFMUstateSize.
///
/// # Safety
/// See the module documentation.
pub unsafe fn fmi2_serialized_fmu_state_size<M: Fmi2Model>(
    c: fmi2Component,
    fmu_state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    let f = Func::SerializedFMUstateSize;
    let body = |inst: &mut Instance<M>| {
        // SAFETY: NULL or one of this FMU's states (contract).
        let Some(saved) = (unsafe { saved_state_mut::<M>(fmu_state) }) else {
            return inst.arg_error(f, "FMUstate is NULL or not a state of this FMU");
        };
        // SAFETY: NULL or one writable size_t (contract).
        let Some(mut out) = (unsafe { out_ref(size) }) else {
            return inst.arg_error(f, "size is NULL");
        };
        if let Err(e) = M::check_serializable(&saved.model) {
            return inst.refused(f, &e);
        }
        out.set(0, serial::framed_len(M::serialized_len(&saved.model)));
        Status::Ok
    };
    // SAFETY: module contract.
    unsafe { guarded::<M>(c, f, body) }
}

/// fmi2SerializeFMUstate: `size` must be exactly what
/// fmi2SerializedFMUstateSize returned.
///
/// # Safety
/// See the module documentation.
pub unsafe fn fmi2_serialize_fmu_state<M: Fmi2Model>(
    c: fmi2Component,
    fmu_state: fmi2FMUstate,
    serialized_state: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    let f = Func::SerializeFMUstate;
    let body = |inst: &mut Instance<M>| {
        // SAFETY: NULL or one of this FMU's states (contract).
        let Some(saved) = (unsafe { saved_state_mut::<M>(fmu_state) }) else {
            return inst.arg_error(f, "FMUstate is NULL or not a state of this FMU");
        };
        if let Err(e) = M::check_serializable(&saved.model) {
            return inst.refused(f, &e);
        }
        let blob = serialize(saved);
        if size != blob.len() {
            return inst.arg_error(
                f,
                format!("size {size} is not the serialized size {}", blob.len()),
            );
        }
        // SAFETY: NULL or `size` writable bytes (contract).
        let Some(mut out) = (unsafe { out_slice(serialized_state as *mut u8, size) }) else {
            return inst.arg_error(f, "serializedState is NULL");
        };
        out.copy_from(&blob);
        Status::Ok
    };
    // SAFETY: module contract.
    unsafe { guarded::<M>(c, f, body) }
}

/// fmi2DeSerializeFMUstate: a new state if `*FMUstate` is NULL, else the
/// existing one is overwritten; a refused blob creates or changes nothing.
///
/// # Safety
/// See the module documentation.
pub unsafe fn fmi2_de_serialize_fmu_state<M: Fmi2Model>(
    c: fmi2Component,
    serialized_state: *const fmi2Byte,
    size: usize,
    fmu_state: *mut fmi2FMUstate,
) -> fmi2Status {
    let f = Func::DeSerializeFMUstate;
    let body = |inst: &mut Instance<M>| {
        // SAFETY: NULL or `size` readable bytes (contract).
        let Some(input) = (unsafe { slice_or_empty(serialized_state as *const u8, size) }) else {
            return inst.arg_error(f, format!("serializedState is NULL, size = {size}"));
        };
        if fmu_state.is_null() {
            return inst.arg_error(f, "FMUstate is NULL");
        }
        let blob = input.to_vec();
        let parts = match serial::unframe(M::guid(), &blob) {
            Ok(p) => p,
            Err(why) => return inst.arg_error(f, why),
        };
        let state = LayerState::from_code(parts.state_code).filter(|s| *s != LayerState::Fatal);
        let (Some(state), Some(phase)) = (state, phase_from_code(parts.phase_code)) else {
            return inst.arg_error(f, "invalid state machine codes in the header");
        };
        let model = match M::deserialize_state(parts.payload) {
            Ok(m) => m,
            // Nothing of the instance changed: always fmi2Error.
            Err(e) => return inst.refused(f, &e),
        };
        let saved = SavedState {
            tag: STATE_TAG,
            state,
            phase,
            model,
        };
        // SAFETY: one in/out state pointer, checked non-NULL above.
        unsafe { store(inst, f, fmu_state, saved) }
    };
    // SAFETY: module contract.
    unsafe { guarded::<M>(c, f, body) }
}

/// fmi2GetDirectionalDerivative: not provided (providesDirectionalDerivative
/// is false); logged, fmi2Error, no state change.
///
/// # Safety
/// See the module documentation.
pub unsafe fn fmi2_get_directional_derivative<M: Fmi2Model>(
    c: fmi2Component,
    _v_unknown_ref: *const fmi2ValueReference,
    _n_unknown: usize,
    _v_known_ref: *const fmi2ValueReference,
    _n_known: usize,
    _dv_known: *const fmi2Real,
    _dv_unknown: *mut fmi2Real,
) -> fmi2Status {
    let f = Func::GetDirectionalDerivative;
    let body = |inst: &mut Instance<M>| {
        inst.arg_error(
            f,
            "not provided by this FMU (providesDirectionalDerivative=\"false\")",
        )
    };
    // SAFETY: module contract.
    unsafe { guarded::<M>(c, f, body) }
}

// ---------------------------------------------------------------------------
// Co-simulation
// ---------------------------------------------------------------------------

/// fmi2SetRealInputDerivatives.
///
/// # Safety
/// See the module documentation.
pub unsafe fn fmi2_set_real_input_derivatives<M: Fmi2Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *const fmi2Real,
) -> fmi2Status {
    let f = Func::SetRealInputDerivatives;
    let body = |inst: &mut Instance<M>| {
        // SAFETY: the three arrays hold `nvr` elements (contract).
        let arrays = unsafe {
            (
                slice_or_empty(vr, nvr),
                slice_or_empty(order, nvr),
                slice_or_empty(value, nvr),
            )
        };
        let (Some(vrs), Some(orders), Some(values)) = arrays else {
            return inst.arg_error(f, format!("vr[], order[] or value[] is NULL, nvr = {nvr}"));
        };
        let phase = inst.phase_now();
        let mut status = Status::Ok;
        for i in 0..nvr {
            let r = inst.model.set_real_input_derivative(
                vrs.get(i),
                orders.get(i),
                values.get(i),
                phase,
            );
            if let Err(e) = r {
                status = status.max(inst.value_error(f, &e, false));
                if Instance::<M>::stops(status) {
                    return status;
                }
            }
        }
        status
    };
    // SAFETY: module contract.
    unsafe { guarded::<M>(c, f, body) }
}

/// fmi2GetRealOutputDerivatives.
///
/// # Safety
/// See the module documentation.
pub unsafe fn fmi2_get_real_output_derivatives<M: Fmi2Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *mut fmi2Real,
) -> fmi2Status {
    let f = Func::GetRealOutputDerivatives;
    let body = |inst: &mut Instance<M>| {
        // SAFETY: the three arrays hold `nvr` elements (contract).
        let arrays = unsafe {
            (
                slice_or_empty(vr, nvr),
                slice_or_empty(order, nvr),
                out_slice(value, nvr),
            )
        };
        let (Some(vrs), Some(orders), Some(mut out)) = arrays else {
            return inst.arg_error(f, format!("vr[], order[] or value[] is NULL, nvr = {nvr}"));
        };
        let mut status = Status::Ok;
        for i in 0..nvr {
            match inst
                .model
                .get_real_output_derivative(vrs.get(i), orders.get(i))
            {
                Ok(v) => out.set(i, v),
                Err(e) => {
                    status = status.max(inst.value_error(f, &e, false));
                    if Instance::<M>::stops(status) {
                        return status;
                    }
                }
            }
        }
        status
    };
    // SAFETY: module contract.
    unsafe { guarded::<M>(c, f, body) }
}

/// fmi2DoStep: `h` must be finite and > 0 and the communication point
/// finite (else fmi2Error, no state change); whether the point matches the
/// model's time is the model's check.
///
/// # Safety
/// See the module documentation.
pub unsafe fn fmi2_do_step<M: Fmi2Model>(
    c: fmi2Component,
    current_communication_point: fmi2Real,
    communication_step_size: fmi2Real,
    no_set_fmu_state_prior_to_current_point: fmi2Boolean,
) -> fmi2Status {
    let f = Func::DoStep;
    let (t, h) = (current_communication_point, communication_step_size);
    let body = |inst: &mut Instance<M>| {
        if !(h.is_finite() && h > 0.0) {
            return inst.arg_error(
                f,
                format!("communicationStepSize {h} is not finite and > 0"),
            );
        }
        if !t.is_finite() {
            return inst.arg_error(f, format!("currentCommunicationPoint {t} is not finite"));
        }
        trace(inst, || format!("{}: t = {t}, h = {h}", f.name()));
        let no_prior = truth(no_set_fmu_state_prior_to_current_point);
        let r = inst.model.do_step(t, h, no_prior, &inst.logger);
        inst.step_result(r)
    };
    // SAFETY: module contract.
    unsafe { guarded::<M>(c, f, body) }
}

/// fmi2CancelStep: always an illegal call (no step is ever pending).
///
/// # Safety
/// See the module documentation.
pub unsafe fn fmi2_cancel_step<M: Fmi2Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: module contract. The allowed-state mask is empty, so the body
    // never runs.
    unsafe { guarded::<M>(c, Func::CancelStep, |_| Status::Error) }
}

#[allow(non_upper_case_globals)]
fn kind_name(kind: fmi2StatusKind) -> Option<&'static str> {
    match kind {
        fmi2DoStepStatus => Some("fmi2DoStepStatus"),
        fmi2PendingStatus => Some("fmi2PendingStatus"),
        fmi2LastSuccessfulTime => Some("fmi2LastSuccessfulTime"),
        fmi2Terminated => Some("fmi2Terminated"),
        _ => None,
    }
}

/// The shared body of the status getters: `answer` gives the value for the
/// kinds the function provides, `None` means fmi2Discard (logged).
///
/// # Safety
/// See the module documentation.
unsafe fn get_status_value<M: Fmi2Model, T: Copy>(
    c: fmi2Component,
    f: Func,
    kind: fmi2StatusKind,
    value: *mut T,
    answer: impl FnOnce(&M, fmi2StatusKind) -> Option<T>,
) -> fmi2Status {
    let body = |inst: &mut Instance<M>| {
        // SAFETY: NULL or one writable value (contract).
        let Some(mut out) = (unsafe { out_ref(value) }) else {
            return inst.arg_error(f, "value is NULL");
        };
        let Some(name) = kind_name(kind) else {
            return inst.arg_error(f, format!("unknown fmi2StatusKind {kind}"));
        };
        match answer(&inst.model, kind) {
            Some(v) => {
                out.set(0, v);
                Status::Ok
            }
            None => {
                let why = if kind == fmi2DoStepStatus || kind == fmi2PendingStatus {
                    "no asynchronous step is pending (fmi2DoStep never returns fmi2Pending)"
                } else {
                    "not provided by this function"
                };
                inst.logger.log(
                    Status::Discard,
                    LOG_STATUS_WARNING,
                    &format!("{}({name}): {why}", f.name()),
                );
                Status::Discard
            }
        }
    };
    // SAFETY: module contract.
    unsafe { guarded::<M>(c, f, body) }
}

/// fmi2GetStatus: fmi2Discard for every kind (no step is ever pending).
///
/// # Safety
/// See the module documentation.
pub unsafe fn fmi2_get_status<M: Fmi2Model>(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Status,
) -> fmi2Status {
    // SAFETY: module contract.
    unsafe { get_status_value::<M, fmi2Status>(c, Func::GetStatus, s, value, |_, _| None) }
}

/// fmi2GetRealStatus: fmi2LastSuccessfulTime is the model's time; other kinds
/// fmi2Discard.
///
/// # Safety
/// See the module documentation.
pub unsafe fn fmi2_get_real_status<M: Fmi2Model>(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: module contract.
    unsafe {
        get_status_value::<M, fmi2Real>(c, Func::GetRealStatus, s, value, |m, k| {
            (k == fmi2LastSuccessfulTime).then(|| m.time())
        })
    }
}

/// fmi2GetIntegerStatus: fmi2Discard (no integer status is defined).
///
/// # Safety
/// See the module documentation.
pub unsafe fn fmi2_get_integer_status<M: Fmi2Model>(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    // SAFETY: module contract.
    unsafe { get_status_value::<M, fmi2Integer>(c, Func::GetIntegerStatus, s, value, |_, _| None) }
}

/// fmi2GetBooleanStatus: fmi2Terminated is fmi2False (the slave never asks
/// to end the simulation); other kinds fmi2Discard.
///
/// # Safety
/// See the module documentation.
pub unsafe fn fmi2_get_boolean_status<M: Fmi2Model>(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: module contract.
    unsafe {
        get_status_value::<M, fmi2Boolean>(c, Func::GetBooleanStatus, s, value, |_, k| {
            (k == fmi2Terminated).then_some(fmi2False)
        })
    }
}

/// fmi2GetStringStatus: fmi2Discard (fmi2PendingStatus is never defined).
///
/// # Safety
/// See the module documentation.
pub unsafe fn fmi2_get_string_status<M: Fmi2Model>(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    // SAFETY: module contract.
    unsafe { get_status_value::<M, fmi2String>(c, Func::GetStringStatus, s, value, |_, _| None) }
}
