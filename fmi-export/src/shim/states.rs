//! FMU states: get, set, free, serialize and deserialize.
//!
//! Every function here has the safety contract of the `shim` module
//! documentation (mod.rs), which "the module documentation" below means.

use super::*;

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
