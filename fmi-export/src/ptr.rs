//! Every check of a pointer or length handed in by the importer.
//!
//! Arrays are never turned into Rust references: [`InArray`] reads and
//! [`OutArray`] writes element by element through raw pointers, so an
//! importer passing overlapping arrays (legal C) cannot create aliasing
//! `&`/`&mut` references.

use std::any::TypeId;
use std::collections::HashMap;
use std::ffi::CStr;
use std::marker::PhantomData;
use std::mem::{align_of, size_of};
use std::os::raw::c_char;
use std::sync::{LazyLock, Mutex, MutexGuard};

use crate::ffi::{fmi2Component, fmi2FMUstate};
use crate::instance::{Instance, SavedState, INSTANCE_TAG, STATE_TAG};
use crate::model::Fmi2Model;

/// Whether `n` elements of `T` starting at `p` form a plausible array:
/// non-NULL (unless `n == 0`), aligned, and not larger than `isize::MAX`
/// bytes.
fn plausible_array<T>(p: *const T, n: usize) -> bool {
    if n == 0 {
        return true;
    }
    !p.is_null()
        && (p as usize).is_multiple_of(align_of::<T>())
        && n.checked_mul(size_of::<T>().max(1))
            .is_some_and(|bytes| bytes <= isize::MAX as usize)
}

/// A read-only C array `const T a[n]`.
#[derive(Clone, Copy)]
pub(crate) struct InArray<'a, T: Copy> {
    ptr: *const T,
    len: usize,
    _life: PhantomData<&'a T>,
}

impl<T: Copy> InArray<'_, T> {
    pub(crate) fn len(&self) -> usize {
        self.len
    }

    pub(crate) fn get(&self, i: usize) -> T {
        assert!(i < self.len, "InArray index out of range");
        // SAFETY: `slice_or_empty` checked that `ptr` is non-NULL and aligned
        // when `len > 0`, and its caller guarantees `len` readable elements;
        // `i < len` was asserted above.
        unsafe { self.ptr.add(i).read() }
    }

    pub(crate) fn iter(&self) -> impl Iterator<Item = T> + '_ {
        (0..self.len).map(|i| self.get(i))
    }

    /// A copy in memory the layer owns.
    pub(crate) fn to_vec(self) -> Vec<T> {
        let mut v = Vec::with_capacity(self.len);
        if self.len > 0 {
            // SAFETY: `ptr` holds `len` readable elements (see `get`); `v` is
            // a fresh allocation of capacity `len`, so the ranges cannot
            // overlap, and `set_len` follows the initialising copy.
            unsafe {
                std::ptr::copy_nonoverlapping(self.ptr, v.as_mut_ptr(), self.len);
                v.set_len(self.len);
            }
        }
        v
    }
}

/// A writable C array `T a[n]`.
pub(crate) struct OutArray<'a, T: Copy> {
    ptr: *mut T,
    len: usize,
    _life: PhantomData<&'a mut T>,
}

impl<T: Copy> OutArray<'_, T> {
    pub(crate) fn set(&mut self, i: usize, value: T) {
        assert!(i < self.len, "OutArray index out of range");
        // SAFETY: `out_slice` checked that `ptr` is non-NULL and aligned when
        // `len > 0`, and its caller guarantees `len` writable elements;
        // `i < len` was asserted above. `T: Copy` has no destructor to skip.
        unsafe { self.ptr.add(i).write(value) }
    }

    /// Reads element `i` back (for in/out parameters such as `fmi2FMUstate*`).
    pub(crate) fn get(&self, i: usize) -> T {
        assert!(i < self.len, "OutArray index out of range");
        // SAFETY: as in `set`; the element is readable as well as writable
        // (the importer passes an initialised in/out value).
        unsafe { self.ptr.add(i).read() }
    }

    /// Writes all of `src`, which must have exactly `len` elements.
    pub(crate) fn copy_from(&mut self, src: &[T]) {
        assert_eq!(src.len(), self.len, "OutArray length mismatch");
        if self.len > 0 {
            // SAFETY: `ptr` holds `len` writable elements (see `set`); `src`
            // is memory the layer owns, disjoint from the importer's buffer.
            unsafe { std::ptr::copy_nonoverlapping(src.as_ptr(), self.ptr, self.len) }
        }
    }
}

/// `const T a[n]` from the importer; NULL is accepted when `n == 0`.
/// `None` means NULL (or misaligned) with `n > 0`.
///
/// # Safety
/// When `p` is non-NULL it must point to `n` readable `T`s that stay valid
/// for `'a`.
pub(crate) unsafe fn slice_or_empty<'a, T: Copy>(p: *const T, n: usize) -> Option<InArray<'a, T>> {
    plausible_array(p, n).then_some(InArray {
        ptr: p,
        len: n,
        _life: PhantomData,
    })
}

/// `T a[n]` from the importer to write results into; NULL is accepted when
/// `n == 0`.
///
/// # Safety
/// When `p` is non-NULL it must point to `n` writable `T`s that stay valid
/// for `'a`.
pub(crate) unsafe fn out_slice<'a, T: Copy>(p: *mut T, n: usize) -> Option<OutArray<'a, T>> {
    plausible_array(p as *const T, n).then_some(OutArray {
        ptr: p,
        len: n,
        _life: PhantomData,
    })
}

/// A single out-parameter `T* p`; `None` for NULL or misaligned.
///
/// # Safety
/// When `p` is non-NULL it must point to one writable `T`.
pub(crate) unsafe fn out_ref<'a, T: Copy>(p: *mut T) -> Option<OutArray<'a, T>> {
    if p.is_null() {
        return None;
    }
    // SAFETY: forwarded to the caller: `p` is one writable `T`.
    unsafe { out_slice(p, 1) }
}

/// A NUL-terminated C string; `None` for NULL.
///
/// # Safety
/// When `p` is non-NULL it must point to a NUL-terminated string valid for
/// `'a`.
pub(crate) unsafe fn c_str<'a>(p: *const c_char) -> Option<&'a CStr> {
    if p.is_null() {
        return None;
    }
    // SAFETY: non-NULL and, by the caller's contract, NUL-terminated and
    // valid for 'a.
    Some(unsafe { CStr::from_ptr(p) })
}

/// The addresses of the live instances and saved states of this library,
/// per model type: a pointer is dereferenced only once it is found here, so
/// a freed, foreign or stale pointer is refused without reading memory
/// that may already be reused. It holds addresses only and never changes
/// what an instance computes (instances stay independent).
#[derive(Default)]
struct Live {
    /// Live instances, and whether a call is running on each (a logger
    /// callback calling back into the FMU would otherwise alias the
    /// running call's `&mut`).
    instances: HashMap<(TypeId, usize), bool>,
    /// Live saved states and the instance that owns each (freed with it).
    states: HashMap<(TypeId, usize), usize>,
}

static LIVE: LazyLock<Mutex<Live>> = LazyLock::new(|| Mutex::new(Live::default()));

fn live() -> MutexGuard<'static, Live> {
    // The registry holds plain addresses: a panic while it was locked left
    // nothing half-written.
    LIVE.lock().unwrap_or_else(|e| e.into_inner())
}

fn key<M: Fmi2Model>(p: usize) -> (TypeId, usize) {
    (TypeId::of::<M>(), p)
}

/// Records a new instance (from fmi2Instantiate).
pub(crate) fn register_instance<M: Fmi2Model>(c: fmi2Component) {
    live().instances.insert(key::<M>(c as usize), false);
}

/// Forgets an instance (fmi2FreeInstance) and returns the saved states it
/// owned, which the caller frees. `None` if `c` is not a live instance.
pub(crate) fn unregister_instance<M: Fmi2Model>(c: fmi2Component) -> Option<Vec<fmi2FMUstate>> {
    let mut live = live();
    live.instances.remove(&key::<M>(c as usize))?;
    let owned: Vec<(TypeId, usize)> = live
        .states
        .iter()
        .filter(|(k, owner)| k.0 == TypeId::of::<M>() && **owner == c as usize)
        .map(|(k, _)| *k)
        .collect();
    for k in &owned {
        live.states.remove(k);
    }
    Some(owned.into_iter().map(|k| k.1 as fmi2FMUstate).collect())
}

/// Records a new saved state owned by instance `owner`.
pub(crate) fn register_state<M: Fmi2Model>(s: fmi2FMUstate, owner: usize) {
    live().states.insert(key::<M>(s as usize), owner);
}

/// Forgets a saved state (fmi2FreeFMUstate); false if it is not live.
pub(crate) fn unregister_state<M: Fmi2Model>(s: fmi2FMUstate) -> bool {
    live().states.remove(&key::<M>(s as usize)).is_some()
}

/// Marks the live instance `c` busy for one call and returns true; false
/// if `c` is not a live instance (NULL, freed, another model's) or a call
/// on it is still running (re-entry from a callback). After true, the
/// caller forms the instance's `&mut` (with [`instance_mut`]) and calls
/// [`leave_instance`] when done.
pub(crate) fn enter_instance<M: Fmi2Model>(c: fmi2Component) -> bool {
    match live().instances.get_mut(&key::<M>(c as usize)) {
        Some(busy) if !*busy => {
            *busy = true;
            true
        }
        _ => false,
    }
}

/// Ends the call [`enter_instance`] began.
pub(crate) fn leave_instance<M: Fmi2Model>(c: fmi2Component) {
    if let Some(busy) = live().instances.get_mut(&key::<M>(c as usize)) {
        *busy = false;
    }
}

/// The instance behind a component pointer. `None` for NULL, a misaligned
/// pointer, or one that is not a live instance of this layer (looked up in
/// the registry of live addresses before anything is read; the tag is
/// checked as well).
///
/// # Safety
/// `c` must be NULL or a value returned by [`crate::shim::fmi2_instantiate`]
/// for the same `M` (a freed one is refused), and no other reference to the
/// instance may be live for `'a` ([`enter_instance`] guards re-entry).
pub(crate) unsafe fn instance_mut<'a, M: Fmi2Model>(
    c: fmi2Component,
) -> Option<&'a mut Instance<M>> {
    let p = c as *mut Instance<M>;
    if p.is_null() || !(p as usize).is_multiple_of(align_of::<Instance<M>>()) {
        return None;
    }
    if !live().instances.contains_key(&key::<M>(p as usize)) {
        return None;
    }
    // SAFETY: `p` is a live instance (registered at instantiation, removed
    // before it is freed) created by `Box::into_raw`; no other reference is
    // live by the caller's contract. The tag is read through the raw
    // pointer before a reference is formed.
    if unsafe { std::ptr::addr_of!((*p).tag).read() } != INSTANCE_TAG {
        return None;
    }
    // SAFETY: as above.
    Some(unsafe { &mut *p })
}

/// The saved state behind an `fmi2FMUstate`; `None` for NULL, misaligned, or
/// not a live state of this layer (looked up in the registry before anything
/// is read, as for instances).
///
/// # Safety
/// `s` must be NULL or a value produced by fmi2GetFMUstate or
/// fmi2DeSerializeFMUstate of an instance of the same `M` (a freed one is
/// refused), and no other reference to it may be live for `'a`.
pub(crate) unsafe fn saved_state_mut<'a, M: Fmi2Model>(
    s: fmi2FMUstate,
) -> Option<&'a mut SavedState<M>> {
    let p = s as *mut SavedState<M>;
    if p.is_null() || !(p as usize).is_multiple_of(align_of::<SavedState<M>>()) {
        return None;
    }
    if !live().states.contains_key(&key::<M>(p as usize)) {
        return None;
    }
    // SAFETY: `p` is a live state (registered when it was allocated, removed
    // before it is freed) created by `Box::into_raw`; no other reference is
    // live by the caller's contract. The tag is read before a reference.
    if unsafe { std::ptr::addr_of!((*p).tag).read() } != STATE_TAG {
        return None;
    }
    // SAFETY: as above.
    Some(unsafe { &mut *p })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn null_is_fine_for_empty_arrays_only() {
        // SAFETY: NULL pointers are never dereferenced.
        unsafe {
            assert!(slice_or_empty::<u32>(std::ptr::null(), 0).is_some());
            assert!(slice_or_empty::<u32>(std::ptr::null(), 1).is_none());
            assert!(out_slice::<f64>(std::ptr::null_mut(), 0).is_some());
            assert!(out_slice::<f64>(std::ptr::null_mut(), 3).is_none());
            assert!(out_ref::<f64>(std::ptr::null_mut()).is_none());
            assert!(c_str(std::ptr::null()).is_none());
        }
    }

    #[test]
    fn reads_and_writes_elementwise() {
        let input = [1u32, 2, 3];
        let mut output = [0f64; 3];
        // SAFETY: both arrays are local and outlive the views.
        unsafe {
            let a = slice_or_empty(input.as_ptr(), input.len()).unwrap();
            let mut b = out_slice(output.as_mut_ptr(), output.len()).unwrap();
            for (i, v) in a.iter().enumerate() {
                b.set(i, f64::from(v) * 0.5);
            }
        }
        assert_eq!(output, [0.5, 1.0, 1.5]);
    }

    #[test]
    fn misaligned_and_oversized_arrays_are_refused() {
        let buf = [0u64; 2];
        let misaligned = (buf.as_ptr() as *const u8).wrapping_add(1) as *const u32;
        // SAFETY: the refused pointers are never dereferenced.
        unsafe {
            assert!(slice_or_empty(misaligned, 1).is_none());
            assert!(slice_or_empty(buf.as_ptr(), usize::MAX / 4).is_none());
        }
    }
}
