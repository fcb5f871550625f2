//! The one FMI 2.0 Co-Simulation importer of the workspace, used by the
//! `fmu` tool and by every test crate that loads an FMU's binary: the
//! library and its 34 functions ([`Api`], resolved with libloading, types
//! from `fmi_export::ffi`), the logger callback that collects each message
//! and can forward it ([`Collector`], [`Record`]), and an [`Instance`]
//! whose methods make the calls with valid buffers and return the raw
//! `fmi2Status`, so a test can check any status and a tool can turn it
//! into its own errors ([`Status`]).
//!
//! The logger callback: stable Rust cannot define a C-variadic function, so
//! the collecting logger is an ordinary `extern "C"` function of the five
//! fixed arguments, transmuted to the variadic `fmi2CallbackLogger` type
//! ([`as_logger`]). That is sound on the C ABIs this runs on (x86-64 System
//! V, AArch64 AAPCS): fixed arguments are passed identically to variadic and
//! non-variadic callees, and the callback never reads variadic arguments.
//! It does not need to: the export layer escapes '%' ("%%") and '#' ("##"),
//! so a message has no conversions; [`Record::text`] undoes the escaping as
//! printf would. Messages reach their [`Collector`] through
//! componentEnvironment, never through a global.

mod api;
mod instance;
mod logger;

pub use api::{Api, LoadError, FMI2_FUNCTIONS};
pub use fmi_export::ffi;
pub use instance::{Instance, Instantiate};
pub use logger::{as_logger, c_string, collecting_logger, Collector, Echo, Fixed, Record};

use fmi_export::ffi::*;
use std::fmt;
use std::path::PathBuf;

/// An FMI 2.0 status as a Rust value, ordered as the enumeration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    Ok,
    Warning,
    Discard,
    Error,
    Fatal,
    Pending,
    /// A value outside the fmi2Status enumeration.
    Unknown(i32),
}

impl Status {
    #[allow(non_upper_case_globals)] // the C names of the constants
    pub fn from_c(s: fmi2Status) -> Status {
        match s {
            fmi2OK => Status::Ok,
            fmi2Warning => Status::Warning,
            fmi2Discard => Status::Discard,
            fmi2Error => Status::Error,
            fmi2Fatal => Status::Fatal,
            fmi2Pending => Status::Pending,
            other => Status::Unknown(other),
        }
    }

    /// fmi2OK or fmi2Warning: the call did what was asked.
    pub fn is_success(self) -> bool {
        matches!(self, Status::Ok | Status::Warning)
    }
}

impl fmt::Display for Status {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Status::Ok => f.write_str("fmi2OK"),
            Status::Warning => f.write_str("fmi2Warning"),
            Status::Discard => f.write_str("fmi2Discard"),
            Status::Error => f.write_str("fmi2Error"),
            Status::Fatal => f.write_str("fmi2Fatal"),
            Status::Pending => f.write_str("fmi2Pending"),
            Status::Unknown(s) => write!(f, "status {s} (not an fmi2Status)"),
        }
    }
}

/// A crate's cdylib as a test of that crate sees it: the newer of
/// target/<profile>/deps/lib<name>.so (what `cargo test` rebuilds with the
/// lib target) and target/<profile>/lib<name>.so (what `cargo build`
/// uplifts), found from the test binary in target/<profile>/deps/.
pub fn cdylib_beside_test(name: &str) -> PathBuf {
    let exe = std::env::current_exe().expect("current_exe");
    let deps = exe.parent().expect("target/<profile>/deps/<test>");
    let profile = deps.parent().expect("target/<profile>/deps");
    let file = libloading::library_filename(name);
    let modified = |p: &PathBuf| std::fs::metadata(p).and_then(|m| m.modified()).ok();
    [deps.join(&file), profile.join(&file)]
        .into_iter()
        .filter(|p| p.exists())
        .max_by_key(modified)
        .unwrap_or_else(|| {
            panic!(
                "no {} in {} or {}; run `cargo build`",
                file.to_string_lossy(),
                profile.display(),
                deps.display()
            )
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn statuses_map_and_order() {
        assert_eq!(Status::from_c(fmi2OK), Status::Ok);
        assert_eq!(Status::from_c(fmi2Pending), Status::Pending);
        assert_eq!(Status::from_c(9), Status::Unknown(9));
        assert!(Status::Warning < Status::Error);
        assert!(Status::Warning.is_success() && !Status::Discard.is_success());
        assert_eq!(Status::Error.to_string(), "fmi2Error");
    }

    #[test]
    fn messages_are_unescaped() {
        let r = Record {
            instance: "i".into(),
            status: fmi2OK,
            category: "c".into(),
            raw: "100%% ##r1## done".into(),
        };
        assert_eq!(r.text(), "100% #r1# done");
        assert_eq!(r.to_string(), "[i] fmi2OK c: 100% #r1# done");
    }
}
