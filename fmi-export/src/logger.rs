//! The importer's logger: escaping, category filtering, fmi2SetDebugLogging.

use std::cell::Cell;
use std::ffi::CString;

use crate::ffi::{
    fmi2CallbackLogger, fmi2ComponentEnvironment, fmi2Discard, fmi2Error, fmi2Fatal, fmi2OK,
    fmi2Status, fmi2Warning,
};
use crate::model::{Log, Status};

/// Category of the layer's call trace (fmi2Instantiate, fmi2SetupExperiment
/// and fmi2DoStep with their arguments).
pub const LOG_ALL: &str = "logAll";
/// Category of the layer's life-cycle messages (instantiate, modes, reset).
pub const LOG_EVENTS: &str = "logEvents";
/// Category of the layer's warnings (and of its fmi2Discard messages).
pub const LOG_STATUS_WARNING: &str = "logStatusWarning";
/// Category of the layer's errors: illegal call sequences, bad arguments.
pub const LOG_STATUS_ERROR: &str = "logStatusError";
/// Category of panics turned into fmi2Fatal.
pub const LOG_STATUS_FATAL: &str = "logStatusFatal";

/// The categories the layer logs under; a model's
/// [`crate::Fmi2Model::LOG_CATEGORIES`] must contain all of them (and the
/// modelDescription must declare them).
pub const LAYER_LOG_CATEGORIES: &[&str] = &[
    LOG_EVENTS,
    LOG_STATUS_WARNING,
    LOG_STATUS_ERROR,
    LOG_STATUS_FATAL,
    LOG_ALL,
];

pub(crate) fn status_to_c(s: Status) -> fmi2Status {
    match s {
        Status::Ok => fmi2OK,
        Status::Warning => fmi2Warning,
        Status::Discard => fmi2Discard,
        Status::Error => fmi2Error,
        Status::Fatal => fmi2Fatal,
    }
}

/// FMI 2.0 hands `message` to printf-like formatting, where '%' starts a
/// conversion and '#' starts a value reference (`#r12#`); both are doubled.
/// An interior NUL would end the C string early and is shown as `\0`.
pub fn escape_message(message: &str) -> CString {
    let mut out = String::with_capacity(message.len() + 8);
    for ch in message.chars() {
        match ch {
            '%' => out.push_str("%%"),
            '#' => out.push_str("##"),
            '\0' => out.push_str("\\0"),
            c => out.push(c),
        }
    }
    CString::new(out).expect("NUL bytes were replaced")
}

fn category_c(category: &str) -> CString {
    CString::new(category.replace('\0', "")).expect("NUL bytes were removed")
}

/// Where messages go: the logger callback, the environment and the instance
/// name, copied out of fmi2CallbackFunctions at instantiation.
#[derive(Clone)]
pub(crate) struct LogSink {
    callback: fmi2CallbackLogger,
    env: fmi2ComponentEnvironment,
    name: CString,
}

impl LogSink {
    pub(crate) fn new(
        callback: fmi2CallbackLogger,
        env: fmi2ComponentEnvironment,
        name: CString,
    ) -> Self {
        LogSink {
            callback,
            env,
            name,
        }
    }

    /// Passes one message to the callback, unfiltered.
    pub(crate) fn emit(&self, status: Status, category: &str, message: &str) {
        let Some(cb) = self.callback else { return };
        let category = category_c(category);
        let message = escape_message(message);
        // SAFETY: `cb` is the importer's logger (FMI 2.0 makes it callable for
        // the instance's lifetime); every string argument is NUL-terminated
        // and lives across the call; the message needs no variadic
        // arguments because every '%' is escaped.
        unsafe {
            cb(
                self.env,
                self.name.as_ptr(),
                status_to_c(status),
                category.as_ptr(),
                message.as_ptr(),
            )
        }
    }
}

/// The instance's [`Log`]: category filtering plus the worst status logged
/// during the current call, which raises an fmi2OK result to fmi2Warning.
pub(crate) struct Logger {
    sink: LogSink,
    /// The model's categories (the layer's are among them).
    categories: &'static [&'static str],
    logging_on: bool,
    /// Set by fmi2SetDebugLogging(fmi2True, 0, NULL) and by loggingOn at
    /// instantiation: every category, including undeclared ones.
    all: bool,
    enabled: Vec<bool>,
    worst: Cell<Status>,
}

impl Logger {
    pub(crate) fn new(
        sink: LogSink,
        categories: &'static [&'static str],
        logging_on: bool,
    ) -> Self {
        Logger {
            sink,
            categories,
            logging_on,
            all: logging_on,
            enabled: vec![logging_on; categories.len()],
            worst: Cell::new(Status::Ok),
        }
    }

    pub(crate) fn sink(&self) -> &LogSink {
        &self.sink
    }

    /// Forgets the worst status of the previous call.
    pub(crate) fn begin_call(&self) {
        self.worst.set(Status::Ok);
    }

    /// Warning if a message of status Warning or worse was logged since
    /// [`Logger::begin_call`], else Ok.
    pub(crate) fn call_floor(&self) -> Status {
        self.worst.get().min(Status::Warning)
    }

    /// fmi2SetDebugLogging. All names are checked before anything changes;
    /// the first unknown one is returned.
    ///
    /// - on, no categories: every category;
    /// - on, some categories: exactly those;
    /// - off, no categories: none (errors still reach the importer);
    /// - off, some categories: those are switched off, the rest unchanged.
    pub(crate) fn set_debug_logging<'n>(
        &mut self,
        on: bool,
        names: &[&'n str],
    ) -> Result<(), &'n str> {
        let mut idx = Vec::with_capacity(names.len());
        for name in names {
            match self.categories.iter().position(|c| c == name) {
                Some(i) => idx.push(i),
                None => return Err(name),
            }
        }
        if names.is_empty() {
            self.logging_on = on;
            self.all = on;
            self.enabled.iter_mut().for_each(|e| *e = on);
        } else if on {
            self.logging_on = true;
            self.all = false;
            self.enabled.iter_mut().for_each(|e| *e = false);
            idx.iter().for_each(|&i| self.enabled[i] = true);
        } else {
            self.all = false;
            idx.iter().for_each(|&i| self.enabled[i] = false);
        }
        Ok(())
    }

    /// Logs a layer message whose text is only built when it is enabled.
    pub(crate) fn log_with(
        &self,
        status: Status,
        category: &str,
        message: impl FnOnce() -> String,
    ) {
        if status >= Status::Error || self.enabled(category) {
            self.log(status, category, &message());
        }
    }
}

impl Log for Logger {
    fn enabled(&self, category: &str) -> bool {
        if !self.logging_on {
            return false;
        }
        match self.categories.iter().position(|c| *c == category) {
            Some(i) => self.enabled[i],
            None => self.all,
        }
    }

    fn log(&self, status: Status, category: &str, message: &str) {
        if status > self.worst.get() {
            self.worst.set(status);
        }
        if status >= Status::Error || self.enabled(category) {
            self.sink.emit(status, category, message);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escapes_percent_hash_and_nul() {
        assert_eq!(
            escape_message("100% #r1# a\0b").to_str().unwrap(),
            "100%% ##r1## a\\0b"
        );
        assert_eq!(escape_message("plain").to_str().unwrap(), "plain");
    }

    fn logger(on: bool) -> Logger {
        let sink = LogSink::new(None, std::ptr::null_mut(), CString::new("x").unwrap());
        Logger::new(
            sink,
            &["logEvents", "logStatusError", "logAll", "model"],
            on,
        )
    }

    #[test]
    fn filtering_follows_set_debug_logging() {
        let mut l = logger(false);
        assert!(!l.enabled("logEvents"));
        l.set_debug_logging(true, &[]).unwrap();
        assert!(l.enabled("logEvents") && l.enabled("model") && l.enabled("undeclared"));
        l.set_debug_logging(true, &["model"]).unwrap();
        assert!(l.enabled("model") && !l.enabled("logEvents") && !l.enabled("undeclared"));
        l.set_debug_logging(true, &["logEvents"]).unwrap();
        assert!(!l.enabled("model") && l.enabled("logEvents"));
        l.set_debug_logging(true, &[]).unwrap();
        l.set_debug_logging(false, &["logAll"]).unwrap();
        assert!(!l.enabled("logAll") && l.enabled("model"));
        assert_eq!(l.set_debug_logging(true, &["model", "nope"]), Err("nope"));
        assert!(
            !l.enabled("logAll") && l.enabled("model"),
            "nothing changed"
        );
        l.set_debug_logging(false, &[]).unwrap();
        assert!(!l.enabled("model"));
        assert!(logger(true).enabled("logAll"));
    }

    #[test]
    fn worst_status_raises_to_warning_at_most() {
        let l = logger(false);
        l.begin_call();
        assert_eq!(l.call_floor(), Status::Ok);
        l.log(Status::Warning, "model", "w");
        assert_eq!(l.call_floor(), Status::Warning);
        l.log(Status::Error, "model", "e");
        assert_eq!(l.call_floor(), Status::Warning);
        l.begin_call();
        assert_eq!(l.call_floor(), Status::Ok);
    }
}
