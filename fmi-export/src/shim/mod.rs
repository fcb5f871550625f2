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
//!
//! By function group: `lifecycle.rs` (versions, logging, instantiate to
//! free), `values.rs` (getters and setters), `states.rs` (FMU states),
//! `cosim.rs` (derivatives, the step, the status getters); here the guard
//! every body runs in and the helpers they share. The call-sequence table
//! is [`crate::state`].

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

mod cosim;
mod lifecycle;
mod states;
mod values;

pub use cosim::*;
pub use lifecycle::*;
pub use states::*;
pub use values::*;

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
