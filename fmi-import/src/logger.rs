//! The logger callback and the memory callbacks an importer passes to
//! fmi2Instantiate (see the crate documentation for the variadic logger).

use std::ffi::CStr;
use std::fmt;
use std::os::raw::{c_char, c_void};
use std::sync::{Mutex, MutexGuard};

use fmi_export::ffi::*;

use crate::Status;

/// One message the FMU passed to the logger callback.
#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    pub instance: String,
    pub status: fmi2Status,
    pub category: String,
    /// As passed: the escaped printf format.
    pub raw: String,
}

impl Record {
    /// What a printf-style logger prints ("%%" -> "%", "##" -> "#").
    pub fn text(&self) -> String {
        self.raw.replace("%%", "%").replace("##", "#")
    }

    pub fn status(&self) -> Status {
        Status::from_c(self.status)
    }
}

impl fmt::Display for Record {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "[{}] {} {}: {}",
            self.instance,
            self.status(),
            self.category,
            self.text()
        )
    }
}

/// Where a [`Collector`] forwards each message as it arrives.
pub type Echo = Box<dyn Fn(&Record) + Send>;

/// The logger's componentEnvironment: every message of one instance, and
/// where to forward them (nowhere unless set).
#[derive(Default)]
pub struct Collector {
    pub records: Mutex<Vec<Record>>,
    echo: Mutex<Option<Echo>>,
}

/// A lock that a panic elsewhere did not make unusable.
fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

impl Collector {
    /// Forwards each message to `f` from now on (after collecting it).
    pub fn set_echo(&self, f: Option<Echo>) {
        *lock(&self.echo) = f;
    }
    /// Every message so far.
    pub fn records(&self) -> Vec<Record> {
        lock(&self.records).clone()
    }
    pub fn len(&self) -> usize {
        lock(&self.records).len()
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// The messages from the `mark`-th on (a mark taken with `len`).
    pub fn since(&self, mark: usize) -> Vec<Record> {
        lock(&self.records)
            .get(mark..)
            .map(<[_]>::to_vec)
            .unwrap_or_default()
    }
    /// Every message so far, removed.
    pub fn take_all(&self) -> Vec<Record> {
        std::mem::take(&mut *lock(&self.records))
    }
    pub fn clear(&self) {
        lock(&self.records).clear();
    }
    /// This collector as the componentEnvironment of the callbacks; it must
    /// outlive every instance it is passed to.
    pub fn environment(&self) -> fmi2ComponentEnvironment {
        self as *const Collector as *mut c_void
    }
}

/// `p` as a Rust string; "<NULL>" for NULL.
///
/// # Safety
/// `p` is NULL or a NUL-terminated string.
pub unsafe fn c_string(p: *const c_char) -> String {
    if p.is_null() {
        "<NULL>".into()
    } else {
        // SAFETY: by the caller.
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    }
}

unsafe extern "C" fn collect(
    env: fmi2ComponentEnvironment,
    instance: fmi2String,
    status: fmi2Status,
    category: fmi2String,
    message: fmi2String,
) {
    if env.is_null() {
        return;
    }
    // A panic (in a forwarding function) must not unwind into the FMU's C
    // frames.
    let _ = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        // SAFETY: `env` is the Collector passed in the callbacks, alive for
        // the instance's lifetime; the strings are NUL-terminated or NULL.
        let (col, rec) = unsafe {
            (
                &*(env as *const Collector),
                Record {
                    instance: c_string(instance),
                    status,
                    category: c_string(category),
                    raw: c_string(message),
                },
            )
        };
        if let Some(echo) = &*lock(&col.echo) {
            echo(&rec);
        }
        lock(&col.records).push(rec);
    }));
}

/// A logger callback of the five fixed arguments.
pub type Fixed =
    unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String);
type Variadic = unsafe extern "C" fn(
    fmi2ComponentEnvironment,
    fmi2String,
    fmi2Status,
    fmi2String,
    fmi2String,
    ...
);

/// The collecting logger (componentEnvironment: a [`Collector`]) as an
/// `fmi2CallbackLogger`.
pub fn collecting_logger() -> fmi2CallbackLogger {
    as_logger(collect)
}

/// A fixed-arguments logger as an `fmi2CallbackLogger` (see the crate
/// documentation: sound when `f` never reads variadic arguments).
pub fn as_logger(f: Fixed) -> fmi2CallbackLogger {
    // SAFETY: see the crate documentation.
    Some(unsafe { std::mem::transmute::<Fixed, Variadic>(f) })
}

// FMI 2.0 requires both memory callbacks even from an FMU that declares
// canNotUseMemoryManagementFunctions.
pub(crate) unsafe extern "C" fn calloc_cb(nobj: usize, size: usize) -> *mut c_void {
    // SAFETY: calloc has no preconditions.
    unsafe { libc_calloc(nobj, size) }
}

pub(crate) unsafe extern "C" fn free_cb(obj: *mut c_void) {
    // SAFETY: `obj` came from calloc_cb (or is NULL), per FMI 2.0.
    unsafe { libc_free(obj) }
}

extern "C" {
    #[link_name = "calloc"]
    fn libc_calloc(nobj: usize, size: usize) -> *mut c_void;
    #[link_name = "free"]
    fn libc_free(obj: *mut c_void);
}
