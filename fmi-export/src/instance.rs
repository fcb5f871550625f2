//! The instance behind an `fmi2Component`, the saved state behind an
//! `fmi2FMUstate`, and the one place where model results become statuses.

use std::ffi::CString;
use std::fmt::Display;

use crate::logger::{Logger, LOG_STATUS_ERROR};
use crate::model::{Fmi2Model, Log, ModelError, Phase, Status};
use crate::state::{Func, LayerState};

/// Marks a live instance ("FMI2INST"); cleared when it is freed.
pub(crate) const INSTANCE_TAG: u64 = u64::from_le_bytes(*b"FMI2INST");
/// Marks a live saved state ("FMI2SAVE"); cleared when it is freed.
pub(crate) const STATE_TAG: u64 = u64::from_le_bytes(*b"FMI2SAVE");

/// One FMU instance. `repr(C)` keeps `tag` at offset 0 for every `M`.
#[repr(C)]
pub(crate) struct Instance<M: Fmi2Model> {
    pub(crate) tag: u64,
    pub(crate) state: LayerState,
    /// The phase of the last state of normal operation, reported to the
    /// model while in StepFailed, StepCanceled or Error.
    pub(crate) phase: Phase,
    pub(crate) logger: Logger,
    /// fmi2Instantiate's `visible` (kept; the layer has no user interface).
    #[allow(dead_code)]
    pub(crate) visible: bool,
    /// fmi2GetString results, valid until the next fmi2GetString or
    /// fmi2Reset or fmi2FreeInstance.
    pub(crate) strings: Vec<CString>,
    /// The status the previous call returned.
    pub(crate) last_status: Status,
    pub(crate) model: M,
}

/// A saved FMU state: the layer's state machine plus the model's state.
#[repr(C)]
pub(crate) struct SavedState<M: Fmi2Model> {
    pub(crate) tag: u64,
    pub(crate) state: LayerState,
    pub(crate) phase: Phase,
    pub(crate) model: M::State,
}

impl<M: Fmi2Model> Instance<M> {
    pub(crate) fn new(model: M, logger: Logger, visible: bool) -> Self {
        Instance {
            tag: INSTANCE_TAG,
            state: LayerState::Instantiated,
            phase: Phase::Instantiated,
            logger,
            visible,
            strings: Vec::new(),
            last_status: Status::Ok,
            model,
        }
    }

    /// The phase handed to the model.
    pub(crate) fn phase_now(&self) -> Phase {
        self.state.phase().unwrap_or(self.phase)
    }

    pub(crate) fn enter(&mut self, state: LayerState) {
        self.state = state;
        if let Some(p) = state.phase() {
            self.phase = p;
        }
    }

    /// An illegal call: logged, fmi2Error, no state change.
    pub(crate) fn illegal(&self, f: Func) -> Status {
        let state = self.state;
        self.logger.log_with(Status::Error, LOG_STATUS_ERROR, || {
            let why = if f == Func::CancelStep {
                "; no step is ever in progress (fmi2DoStep never returns fmi2Pending)"
            } else {
                ""
            };
            format!("{}: illegal call sequence (state {state}){why}", f.name())
        });
        Status::Error
    }

    /// A bad argument: logged, fmi2Error, no state change.
    pub(crate) fn arg_error(&self, f: Func, message: impl Display) -> Status {
        self.logger.log(
            Status::Error,
            LOG_STATUS_ERROR,
            &format!("{}: {message}", f.name()),
        );
        Status::Error
    }

    fn log_model(&self, f: Func, status: Status, e: &ModelError) {
        self.logger
            .log(status, e.category, &format!("{}: {}", f.name(), e.message));
    }

    /// A model's error from a call that changed nothing (a refusal, a blob
    /// that does not parse): logged, fmi2Error, the state unchanged.
    pub(crate) fn refused(&self, f: Func, e: &ModelError) -> Status {
        self.log_model(f, Status::Error, e);
        Status::Error
    }

    /// The result of a life-cycle call (setup, modes, terminate, reset,
    /// restoring a state): success moves to `next`, a warning too; Discard
    /// (not defined for these functions) and Error move to Error, Fatal to
    /// Fatal.
    pub(crate) fn lifecycle(
        &mut self,
        f: Func,
        r: Result<(), ModelError>,
        next: LayerState,
    ) -> Status {
        let Err(e) = r else {
            self.enter(next);
            return Status::Ok;
        };
        if e.unchanged {
            return self.refused(f, &e);
        }
        let status = match e.status {
            Status::Discard => Status::Error,
            s => s,
        };
        self.log_model(f, status, &e);
        match status {
            Status::Ok | Status::Warning => self.enter(next),
            Status::Error => self.enter(LayerState::Error),
            _ => self.enter(LayerState::Fatal),
        }
        status
    }

    /// fmi2DoStep's model result: Discard means the step could not be
    /// completed (StepFailed); Error and Fatal escalate.
    pub(crate) fn step_result(&mut self, r: Result<(), ModelError>) -> Status {
        let Err(e) = r else { return Status::Ok };
        if e.unchanged {
            return self.refused(Func::DoStep, &e);
        }
        self.log_model(Func::DoStep, e.status, &e);
        match e.status {
            Status::Ok | Status::Warning => {}
            Status::Discard => self.enter(LayerState::StepFailed),
            Status::Error => self.enter(LayerState::Error),
            Status::Fatal => self.enter(LayerState::Fatal),
        }
        e.status
    }

    /// A getter's or setter's model error: logged; the state is unchanged
    /// (the value was not read or not taken) unless the model reports Fatal.
    /// `discard_allowed` is true for the setters, where FMI 2.0 defines
    /// fmi2Discard; elsewhere it becomes fmi2Error.
    pub(crate) fn value_error(&mut self, f: Func, e: &ModelError, discard_allowed: bool) -> Status {
        let status = match e.status {
            Status::Discard if !discard_allowed => Status::Error,
            s => s,
        };
        self.log_model(f, status, e);
        if status == Status::Fatal {
            self.enter(LayerState::Fatal);
        }
        status
    }

    /// Warnings go on, anything worse stops the loop over value references.
    pub(crate) fn stops(status: Status) -> bool {
        status >= Status::Discard
    }

    /// The loop over `n` value references: `call(self, i)` for each in
    /// turn, every model error through [`Instance::value_error`], stopping
    /// at the first that [`Instance::stops`] (the calls before it stay
    /// done); the worst status.
    pub(crate) fn each_value(
        &mut self,
        f: Func,
        n: usize,
        discard_allowed: bool,
        mut call: impl FnMut(&mut Self, usize) -> Result<(), ModelError>,
    ) -> Status {
        let mut status = Status::Ok;
        for i in 0..n {
            if let Err(e) = call(self, i) {
                status = status.max(self.value_error(f, &e, discard_allowed));
                if Self::stops(status) {
                    return status;
                }
            }
        }
        status
    }
}
