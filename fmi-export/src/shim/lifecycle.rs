//! The common functions: versions, logging, the life cycle of an instance
//! (instantiate, set up, initialize, terminate, reset, free).
//!
//! Every function here has the safety contract of the `shim` module
//! documentation (mod.rs), which "the module documentation" below means.

use super::*;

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

/// A life-cycle call without arguments: logged as an event, `call` on the
/// model, and the state `next` when it succeeds.
///
/// # Safety
/// See the module documentation.
unsafe fn transition<M: Fmi2Model>(
    c: fmi2Component,
    f: Func,
    call: fn(&mut M, &dyn Log) -> Result<(), ModelError>,
    next: LayerState,
) -> fmi2Status {
    let body = |inst: &mut Instance<M>| {
        event(inst, || f.name().to_owned());
        let r = call(&mut inst.model, &inst.logger);
        inst.lifecycle(f, r, next)
    };
    // SAFETY: module contract.
    unsafe { guarded::<M>(c, f, body) }
}

/// fmi2EnterInitializationMode.
///
/// # Safety
/// See the module documentation.
pub unsafe fn fmi2_enter_initialization_mode<M: Fmi2Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: module contract.
    unsafe {
        transition::<M>(
            c,
            Func::EnterInitializationMode,
            M::enter_initialization_mode,
            LayerState::InitializationMode,
        )
    }
}

/// fmi2ExitInitializationMode.
///
/// # Safety
/// See the module documentation.
pub unsafe fn fmi2_exit_initialization_mode<M: Fmi2Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: module contract.
    unsafe {
        transition::<M>(
            c,
            Func::ExitInitializationMode,
            M::exit_initialization_mode,
            LayerState::StepComplete,
        )
    }
}

/// fmi2Terminate.
///
/// # Safety
/// See the module documentation.
pub unsafe fn fmi2_terminate<M: Fmi2Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: module contract.
    unsafe { transition::<M>(c, Func::Terminate, M::terminate, LayerState::Terminated) }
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
