//! Co-simulation: input and output derivatives, the step, the status
//! getters; and fmi2GetDirectionalDerivative (not provided).
//!
//! Every function here has the safety contract of the `shim` module
//! documentation (mod.rs), which "the module documentation" below means.

use super::*;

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
        inst.each_value(f, nvr, false, |inst, i| {
            inst.model
                .set_real_input_derivative(vrs.get(i), orders.get(i), values.get(i), phase)
        })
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
        inst.each_value(f, nvr, false, |inst, i| {
            let v = inst
                .model
                .get_real_output_derivative(vrs.get(i), orders.get(i))?;
            out.set(i, v);
            Ok(())
        })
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
