//! Every check of a pointer or length handed in by the importer.
//!
//! Arrays are never turned into Rust references: [`InArray`] reads and
//! [`OutArray`] writes element by element through raw pointers, so an
//! importer passing overlapping arrays (legal C) cannot create aliasing
//! `&`/`&mut` references.

use std::ffi::CStr;
use std::marker::PhantomData;
use std::mem::{align_of, size_of};
use std::os::raw::c_char;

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

/// The instance behind a component pointer. `None` for NULL, a misaligned
/// pointer, or one whose tag does not mark a live instance of this layer (a
/// best-effort check against freed or foreign pointers: reading the tag of
/// such a pointer is already outside the FMI contract).
///
/// # Safety
/// `c` must be NULL or a value returned by [`crate::shim::fmi2_instantiate`]
/// for the same `M` and not yet freed, and no other reference to the instance
/// may be live for `'a`.
pub(crate) unsafe fn instance_mut<'a, M: Fmi2Model>(
    c: fmi2Component,
) -> Option<&'a mut Instance<M>> {
    let p = c as *mut Instance<M>;
    if p.is_null() || !(p as usize).is_multiple_of(align_of::<Instance<M>>()) {
        return None;
    }
    // SAFETY: `p` is non-NULL and aligned and, by the caller's contract, a
    // live instance created by `Box::into_raw` with no other reference.
    let inst = unsafe { &mut *p };
    (inst.tag == INSTANCE_TAG).then_some(inst)
}

/// The saved state behind an `fmi2FMUstate`; `None` for NULL, misaligned, or
/// not tagged as a live state of this layer (best effort, as for instances).
///
/// # Safety
/// `s` must be NULL or a value produced by fmi2GetFMUstate or
/// fmi2DeSerializeFMUstate of an instance of the same `M`, not yet freed, and
/// no other reference to it may be live for `'a`.
pub(crate) unsafe fn saved_state_mut<'a, M: Fmi2Model>(
    s: fmi2FMUstate,
) -> Option<&'a mut SavedState<M>> {
    let p = s as *mut SavedState<M>;
    if p.is_null() || !(p as usize).is_multiple_of(align_of::<SavedState<M>>()) {
        return None;
    }
    // SAFETY: `p` is non-NULL and aligned and, by the caller's contract, a
    // live state created by `Box::into_raw` with no other reference.
    let saved = unsafe { &mut *p };
    (saved.tag == STATE_TAG).then_some(saved)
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
