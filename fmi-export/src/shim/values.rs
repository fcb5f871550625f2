//! The getters and setters of the four variable types.
//!
//! Every function here has the safety contract of the `shim` module
//! documentation (mod.rs), which "the module documentation" below means.

use super::*;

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
        inst.each_value(f, vrs.len(), false, |inst, i| {
            out.set(i, to_c(get(&inst.model, vrs.get(i), phase)?));
            Ok(())
        })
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
        let mut values = converted.into_iter();
        inst.each_value(f, vrs.len(), true, |inst, i| {
            let v = values.next().expect("one value per reference");
            set(&mut inst.model, vrs.get(i), v, phase, &inst.logger)
        })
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
