//! A generic FMI 2.0 Co-Simulation export layer.
//!
//! A model implements [`Fmi2Model`] in safe Rust; this crate owns all of
//! the C side: the 34 common and co-simulation functions ([`shim`]), the C
//! types ([`ffi`]), pointer checks, the call-sequence state machine, the
//! importer's logger, the panic guard and the serialized-state format
//! ([`serial`]). [`export_fmi2!`] expands to the 34 `#[no_mangle]` symbols;
//! a crate that wants them visible to cbindgen writes them by hand, one
//! line each (see [`shim`]).
//!
//! # Call sequence
//!
//! Each function has one mask of allowed states ([`state::Func::allowed`]),
//! the co-simulation table of FMI 2.0.4 section 4.2.4 as the Reference FMUs
//! implement it. A call in any other state logs
//! `"fmi2Xxx: illegal call sequence (state S)"` (category `logStatusError`)
//! and returns fmi2Error **without changing the state**. In Fatal only
//! fmi2FreeInstance is accepted. fmi2GetReal & co. are not allowed in
//! Instantiated (values are defined from initialization mode on).
//!
//! # Errors
//!
//! - **Argument errors** (NULL component: silently; NULL arrays with a
//!   non-zero length, NULL out-pointers, non-finite or non-positive step
//!   sizes, non-finite times, unknown enum values, bad serialized states,
//!   unknown log categories): logged, fmi2Error, state unchanged.
//! - **Value errors** from the getters and setters (unknown value reference,
//!   a value the model refuses): logged, fmi2Error (or fmi2Discard from a
//!   setter), state unchanged: the call had no effect on the state machine,
//!   and the importer may correct the value and go on. The loop over the
//!   value references stops at the first refusal; values before it were set
//!   (or written). A Fatal value error makes the instance Fatal.
//! - **Life-cycle errors** (instantiate, setup, enter/exit initialization,
//!   do_step, terminate, reset, set_state): status Error moves the instance
//!   to Error (then only getters, the FMU-state functions, fmi2Reset,
//!   fmi2FreeInstance and fmi2SetDebugLogging are allowed), Fatal to Fatal.
//!   fmi2Discard is only defined for fmi2DoStep, where it means StepFailed;
//!   elsewhere a model's Discard is treated as Error.
//! - **Warnings**: a model `Err` with status Warning is logged and the call
//!   succeeds with fmi2Warning; any message of status Warning or worse the
//!   model logs through [`Log`] during a call also raises an fmi2OK result to
//!   fmi2Warning.
//! - **Panics**: every function body runs in one `catch_unwind`; a panic is
//!   logged (status fmi2Fatal, category `logStatusFatal`), the instance
//!   becomes Fatal and the call returns fmi2Fatal (fmi2Instantiate: NULL).
//!   This needs `panic = "unwind"` in the profile building the FMU.
//!
//! # Logging
//!
//! The callbacks struct is copied at instantiation. A NULL logger means
//! nothing is logged. Messages are passed as the printf format argument
//! with '%' and '#' doubled, with the instance name and category. Messages
//! of status Error and Fatal are always passed on; others only when logging
//! is on and their category is enabled: `loggingOn` at instantiation
//! enables all categories; `fmi2SetDebugLogging(on, 0, NULL)` enables (or
//! disables) all, `(fmi2True, n, list)` exactly the listed ones,
//! `(fmi2False, n, list)` disables the listed ones. An unknown name is an
//! fmi2Error and changes nothing. The layer logs under
//! [`LAYER_LOG_CATEGORIES`], which [`Fmi2Model::LOG_CATEGORIES`] must
//! contain (debug builds refuse to instantiate otherwise).
//!
//! # FMU states
//!
//! A saved state holds the model's [`Fmi2Model::State`] and the layer's
//! state machine state, so fmi2SetFMUstate returns to exactly where
//! fmi2GetFMUstate was called (also out of Error or StepFailed). The
//! serialized format is described in [`serial`].
//!
//! # Other choices
//!
//! - fmuResourceLocation: see [`resource`]; an unusable location is a
//!   logged warning and the model gets `resource_dir: None`.
//! - No global mutable state: instances are independent, also across
//!   threads (FMI 2.0 forbids concurrent calls on one instance).
//! - fmi2CancelStep is always an illegal call, fmi2GetStatus and the other
//!   status getters return fmi2Discard except fmi2GetRealStatus
//!   (fmi2LastSuccessfulTime, the model's time) and fmi2GetBooleanStatus
//!   (fmi2Terminated, always fmi2False); fmi2GetDirectionalDerivative is not
//!   provided (fmi2Error).
#![deny(unsafe_op_in_unsafe_fn)]

pub mod ffi;
mod instance;
pub mod logger;
pub mod model;
mod ptr;
pub mod resource;
pub mod serial;
pub mod shim;
pub mod state;

pub use logger::LAYER_LOG_CATEGORIES;
pub use model::*;

/// Expands to the 34 FMI 2.0 common and co-simulation functions as
/// `#[no_mangle] extern "C"` symbols of the crate invoking it, each a call of
/// the generic function of [`shim`] for `$model`.
///
/// ```ignore
/// fmi_export::export_fmi2!(MyModel);
/// ```
#[macro_export]
macro_rules! export_fmi2 {
    ($model:ty) => {
        #[allow(non_snake_case, clippy::missing_safety_doc)]
        #[no_mangle]
        pub extern "C" fn fmi2GetTypesPlatform() -> *const ::std::os::raw::c_char {
            $crate::shim::fmi2_get_types_platform()
        }

        #[allow(non_snake_case, clippy::missing_safety_doc)]
        #[no_mangle]
        pub extern "C" fn fmi2GetVersion() -> *const ::std::os::raw::c_char {
            $crate::shim::fmi2_get_version()
        }

        #[allow(non_snake_case, clippy::missing_safety_doc)]
        #[no_mangle]
        pub unsafe extern "C" fn fmi2SetDebugLogging(
            c: $crate::ffi::fmi2Component,
            logging_on: $crate::ffi::fmi2Boolean,
            n_categories: usize,
            categories: *const $crate::ffi::fmi2String,
        ) -> $crate::ffi::fmi2Status {
            unsafe {
                $crate::shim::fmi2_set_debug_logging::<$model>(
                    c,
                    logging_on,
                    n_categories,
                    categories,
                )
            }
        }

        #[allow(non_snake_case, clippy::missing_safety_doc)]
        #[no_mangle]
        pub unsafe extern "C" fn fmi2Instantiate(
            instance_name: $crate::ffi::fmi2String,
            fmu_type: $crate::ffi::fmi2Type,
            fmu_guid: $crate::ffi::fmi2String,
            fmu_resource_location: $crate::ffi::fmi2String,
            functions: *const $crate::ffi::fmi2CallbackFunctions,
            visible: $crate::ffi::fmi2Boolean,
            logging_on: $crate::ffi::fmi2Boolean,
        ) -> $crate::ffi::fmi2Component {
            unsafe {
                $crate::shim::fmi2_instantiate::<$model>(
                    instance_name,
                    fmu_type,
                    fmu_guid,
                    fmu_resource_location,
                    functions,
                    visible,
                    logging_on,
                )
            }
        }

        #[allow(non_snake_case, clippy::missing_safety_doc)]
        #[no_mangle]
        pub unsafe extern "C" fn fmi2FreeInstance(c: $crate::ffi::fmi2Component) {
            unsafe { $crate::shim::fmi2_free_instance::<$model>(c) }
        }

        #[allow(non_snake_case, clippy::missing_safety_doc)]
        #[no_mangle]
        pub unsafe extern "C" fn fmi2SetupExperiment(
            c: $crate::ffi::fmi2Component,
            tolerance_defined: $crate::ffi::fmi2Boolean,
            tolerance: $crate::ffi::fmi2Real,
            start_time: $crate::ffi::fmi2Real,
            stop_time_defined: $crate::ffi::fmi2Boolean,
            stop_time: $crate::ffi::fmi2Real,
        ) -> $crate::ffi::fmi2Status {
            unsafe {
                $crate::shim::fmi2_setup_experiment::<$model>(
                    c,
                    tolerance_defined,
                    tolerance,
                    start_time,
                    stop_time_defined,
                    stop_time,
                )
            }
        }

        #[allow(non_snake_case, clippy::missing_safety_doc)]
        #[no_mangle]
        pub unsafe extern "C" fn fmi2EnterInitializationMode(
            c: $crate::ffi::fmi2Component,
        ) -> $crate::ffi::fmi2Status {
            unsafe { $crate::shim::fmi2_enter_initialization_mode::<$model>(c) }
        }

        #[allow(non_snake_case, clippy::missing_safety_doc)]
        #[no_mangle]
        pub unsafe extern "C" fn fmi2ExitInitializationMode(
            c: $crate::ffi::fmi2Component,
        ) -> $crate::ffi::fmi2Status {
            unsafe { $crate::shim::fmi2_exit_initialization_mode::<$model>(c) }
        }

        #[allow(non_snake_case, clippy::missing_safety_doc)]
        #[no_mangle]
        pub unsafe extern "C" fn fmi2Terminate(
            c: $crate::ffi::fmi2Component,
        ) -> $crate::ffi::fmi2Status {
            unsafe { $crate::shim::fmi2_terminate::<$model>(c) }
        }

        #[allow(non_snake_case, clippy::missing_safety_doc)]
        #[no_mangle]
        pub unsafe extern "C" fn fmi2Reset(
            c: $crate::ffi::fmi2Component,
        ) -> $crate::ffi::fmi2Status {
            unsafe { $crate::shim::fmi2_reset::<$model>(c) }
        }

        #[allow(non_snake_case, clippy::missing_safety_doc)]
        #[no_mangle]
        pub unsafe extern "C" fn fmi2GetReal(
            c: $crate::ffi::fmi2Component,
            vr: *const $crate::ffi::fmi2ValueReference,
            nvr: usize,
            value: *mut $crate::ffi::fmi2Real,
        ) -> $crate::ffi::fmi2Status {
            unsafe { $crate::shim::fmi2_get_real::<$model>(c, vr, nvr, value) }
        }

        #[allow(non_snake_case, clippy::missing_safety_doc)]
        #[no_mangle]
        pub unsafe extern "C" fn fmi2GetInteger(
            c: $crate::ffi::fmi2Component,
            vr: *const $crate::ffi::fmi2ValueReference,
            nvr: usize,
            value: *mut $crate::ffi::fmi2Integer,
        ) -> $crate::ffi::fmi2Status {
            unsafe { $crate::shim::fmi2_get_integer::<$model>(c, vr, nvr, value) }
        }

        #[allow(non_snake_case, clippy::missing_safety_doc)]
        #[no_mangle]
        pub unsafe extern "C" fn fmi2GetBoolean(
            c: $crate::ffi::fmi2Component,
            vr: *const $crate::ffi::fmi2ValueReference,
            nvr: usize,
            value: *mut $crate::ffi::fmi2Boolean,
        ) -> $crate::ffi::fmi2Status {
            unsafe { $crate::shim::fmi2_get_boolean::<$model>(c, vr, nvr, value) }
        }

        #[allow(non_snake_case, clippy::missing_safety_doc)]
        #[no_mangle]
        pub unsafe extern "C" fn fmi2GetString(
            c: $crate::ffi::fmi2Component,
            vr: *const $crate::ffi::fmi2ValueReference,
            nvr: usize,
            value: *mut $crate::ffi::fmi2String,
        ) -> $crate::ffi::fmi2Status {
            unsafe { $crate::shim::fmi2_get_string::<$model>(c, vr, nvr, value) }
        }

        #[allow(non_snake_case, clippy::missing_safety_doc)]
        #[no_mangle]
        pub unsafe extern "C" fn fmi2SetReal(
            c: $crate::ffi::fmi2Component,
            vr: *const $crate::ffi::fmi2ValueReference,
            nvr: usize,
            value: *const $crate::ffi::fmi2Real,
        ) -> $crate::ffi::fmi2Status {
            unsafe { $crate::shim::fmi2_set_real::<$model>(c, vr, nvr, value) }
        }

        #[allow(non_snake_case, clippy::missing_safety_doc)]
        #[no_mangle]
        pub unsafe extern "C" fn fmi2SetInteger(
            c: $crate::ffi::fmi2Component,
            vr: *const $crate::ffi::fmi2ValueReference,
            nvr: usize,
            value: *const $crate::ffi::fmi2Integer,
        ) -> $crate::ffi::fmi2Status {
            unsafe { $crate::shim::fmi2_set_integer::<$model>(c, vr, nvr, value) }
        }

        #[allow(non_snake_case, clippy::missing_safety_doc)]
        #[no_mangle]
        pub unsafe extern "C" fn fmi2SetBoolean(
            c: $crate::ffi::fmi2Component,
            vr: *const $crate::ffi::fmi2ValueReference,
            nvr: usize,
            value: *const $crate::ffi::fmi2Boolean,
        ) -> $crate::ffi::fmi2Status {
            unsafe { $crate::shim::fmi2_set_boolean::<$model>(c, vr, nvr, value) }
        }

        #[allow(non_snake_case, clippy::missing_safety_doc)]
        #[no_mangle]
        pub unsafe extern "C" fn fmi2SetString(
            c: $crate::ffi::fmi2Component,
            vr: *const $crate::ffi::fmi2ValueReference,
            nvr: usize,
            value: *const $crate::ffi::fmi2String,
        ) -> $crate::ffi::fmi2Status {
            unsafe { $crate::shim::fmi2_set_string::<$model>(c, vr, nvr, value) }
        }

        #[allow(non_snake_case, clippy::missing_safety_doc)]
        #[no_mangle]
        pub unsafe extern "C" fn fmi2GetFMUstate(
            c: $crate::ffi::fmi2Component,
            fmu_state: *mut $crate::ffi::fmi2FMUstate,
        ) -> $crate::ffi::fmi2Status {
            unsafe { $crate::shim::fmi2_get_fmu_state::<$model>(c, fmu_state) }
        }

        #[allow(non_snake_case, clippy::missing_safety_doc)]
        #[no_mangle]
        pub unsafe extern "C" fn fmi2SetFMUstate(
            c: $crate::ffi::fmi2Component,
            fmu_state: $crate::ffi::fmi2FMUstate,
        ) -> $crate::ffi::fmi2Status {
            unsafe { $crate::shim::fmi2_set_fmu_state::<$model>(c, fmu_state) }
        }

        #[allow(non_snake_case, clippy::missing_safety_doc)]
        #[no_mangle]
        pub unsafe extern "C" fn fmi2FreeFMUstate(
            c: $crate::ffi::fmi2Component,
            fmu_state: *mut $crate::ffi::fmi2FMUstate,
        ) -> $crate::ffi::fmi2Status {
            unsafe { $crate::shim::fmi2_free_fmu_state::<$model>(c, fmu_state) }
        }

        #[allow(non_snake_case, clippy::missing_safety_doc)]
        #[no_mangle]
        pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
            c: $crate::ffi::fmi2Component,
            fmu_state: $crate::ffi::fmi2FMUstate,
            size: *mut usize,
        ) -> $crate::ffi::fmi2Status {
            unsafe { $crate::shim::fmi2_serialized_fmu_state_size::<$model>(c, fmu_state, size) }
        }

        #[allow(non_snake_case, clippy::missing_safety_doc)]
        #[no_mangle]
        pub unsafe extern "C" fn fmi2SerializeFMUstate(
            c: $crate::ffi::fmi2Component,
            fmu_state: $crate::ffi::fmi2FMUstate,
            serialized_state: *mut $crate::ffi::fmi2Byte,
            size: usize,
        ) -> $crate::ffi::fmi2Status {
            unsafe {
                $crate::shim::fmi2_serialize_fmu_state::<$model>(
                    c,
                    fmu_state,
                    serialized_state,
                    size,
                )
            }
        }

        #[allow(non_snake_case, clippy::missing_safety_doc)]
        #[no_mangle]
        pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
            c: $crate::ffi::fmi2Component,
            serialized_state: *const $crate::ffi::fmi2Byte,
            size: usize,
            fmu_state: *mut $crate::ffi::fmi2FMUstate,
        ) -> $crate::ffi::fmi2Status {
            unsafe {
                $crate::shim::fmi2_de_serialize_fmu_state::<$model>(
                    c,
                    serialized_state,
                    size,
                    fmu_state,
                )
            }
        }

        #[allow(non_snake_case, clippy::missing_safety_doc)]
        #[no_mangle]
        pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
            c: $crate::ffi::fmi2Component,
            v_unknown_ref: *const $crate::ffi::fmi2ValueReference,
            n_unknown: usize,
            v_known_ref: *const $crate::ffi::fmi2ValueReference,
            n_known: usize,
            dv_known: *const $crate::ffi::fmi2Real,
            dv_unknown: *mut $crate::ffi::fmi2Real,
        ) -> $crate::ffi::fmi2Status {
            unsafe {
                $crate::shim::fmi2_get_directional_derivative::<$model>(
                    c,
                    v_unknown_ref,
                    n_unknown,
                    v_known_ref,
                    n_known,
                    dv_known,
                    dv_unknown,
                )
            }
        }

        #[allow(non_snake_case, clippy::missing_safety_doc)]
        #[no_mangle]
        pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
            c: $crate::ffi::fmi2Component,
            vr: *const $crate::ffi::fmi2ValueReference,
            nvr: usize,
            order: *const $crate::ffi::fmi2Integer,
            value: *const $crate::ffi::fmi2Real,
        ) -> $crate::ffi::fmi2Status {
            unsafe {
                $crate::shim::fmi2_set_real_input_derivatives::<$model>(c, vr, nvr, order, value)
            }
        }

        #[allow(non_snake_case, clippy::missing_safety_doc)]
        #[no_mangle]
        pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
            c: $crate::ffi::fmi2Component,
            vr: *const $crate::ffi::fmi2ValueReference,
            nvr: usize,
            order: *const $crate::ffi::fmi2Integer,
            value: *mut $crate::ffi::fmi2Real,
        ) -> $crate::ffi::fmi2Status {
            unsafe {
                $crate::shim::fmi2_get_real_output_derivatives::<$model>(c, vr, nvr, order, value)
            }
        }

        #[allow(non_snake_case, clippy::missing_safety_doc)]
        #[no_mangle]
        pub unsafe extern "C" fn fmi2DoStep(
            c: $crate::ffi::fmi2Component,
            current_communication_point: $crate::ffi::fmi2Real,
            communication_step_size: $crate::ffi::fmi2Real,
            no_set_fmu_state_prior_to_current_point: $crate::ffi::fmi2Boolean,
        ) -> $crate::ffi::fmi2Status {
            unsafe {
                $crate::shim::fmi2_do_step::<$model>(
                    c,
                    current_communication_point,
                    communication_step_size,
                    no_set_fmu_state_prior_to_current_point,
                )
            }
        }

        #[allow(non_snake_case, clippy::missing_safety_doc)]
        #[no_mangle]
        pub unsafe extern "C" fn fmi2CancelStep(
            c: $crate::ffi::fmi2Component,
        ) -> $crate::ffi::fmi2Status {
            unsafe { $crate::shim::fmi2_cancel_step::<$model>(c) }
        }

        #[allow(non_snake_case, clippy::missing_safety_doc)]
        #[no_mangle]
        pub unsafe extern "C" fn fmi2GetStatus(
            c: $crate::ffi::fmi2Component,
            s: $crate::ffi::fmi2StatusKind,
            value: *mut $crate::ffi::fmi2Status,
        ) -> $crate::ffi::fmi2Status {
            unsafe { $crate::shim::fmi2_get_status::<$model>(c, s, value) }
        }

        #[allow(non_snake_case, clippy::missing_safety_doc)]
        #[no_mangle]
        pub unsafe extern "C" fn fmi2GetRealStatus(
            c: $crate::ffi::fmi2Component,
            s: $crate::ffi::fmi2StatusKind,
            value: *mut $crate::ffi::fmi2Real,
        ) -> $crate::ffi::fmi2Status {
            unsafe { $crate::shim::fmi2_get_real_status::<$model>(c, s, value) }
        }

        #[allow(non_snake_case, clippy::missing_safety_doc)]
        #[no_mangle]
        pub unsafe extern "C" fn fmi2GetIntegerStatus(
            c: $crate::ffi::fmi2Component,
            s: $crate::ffi::fmi2StatusKind,
            value: *mut $crate::ffi::fmi2Integer,
        ) -> $crate::ffi::fmi2Status {
            unsafe { $crate::shim::fmi2_get_integer_status::<$model>(c, s, value) }
        }

        #[allow(non_snake_case, clippy::missing_safety_doc)]
        #[no_mangle]
        pub unsafe extern "C" fn fmi2GetBooleanStatus(
            c: $crate::ffi::fmi2Component,
            s: $crate::ffi::fmi2StatusKind,
            value: *mut $crate::ffi::fmi2Boolean,
        ) -> $crate::ffi::fmi2Status {
            unsafe { $crate::shim::fmi2_get_boolean_status::<$model>(c, s, value) }
        }

        #[allow(non_snake_case, clippy::missing_safety_doc)]
        #[no_mangle]
        pub unsafe extern "C" fn fmi2GetStringStatus(
            c: $crate::ffi::fmi2Component,
            s: $crate::ffi::fmi2StatusKind,
            value: *mut $crate::ffi::fmi2String,
        ) -> $crate::ffi::fmi2Status {
            unsafe { $crate::shim::fmi2_get_string_status::<$model>(c, s, value) }
        }
    };
}
