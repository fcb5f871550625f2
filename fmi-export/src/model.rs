//! The contract between the generic FMI 2.0 Co-Simulation layer and a model.
//!
//! A model implements [`Fmi2Model`] in safe Rust; the layer in this module
//! tree owns everything that touches C: the exported functions, pointer
//! checks, the call-sequence state machine, the importer's logger, the panic
//! guard and the framing of serialized states. Every method returns a
//! `Result`; the layer maps it to an `fmi2Status` in exactly one place.

use std::path::PathBuf;

/// An FMI value reference.
pub type ValueRef = u32;

/// The FMI 2.0 status values a model may report.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    Ok,
    Warning,
    Discard,
    Error,
    Fatal,
}

/// Where the instance is in the FMI 2.0 co-simulation state machine, passed
/// to the setters so the model can check a variable's variability and
/// causality against it. In the layer's StepFailed, StepCanceled and Error
/// states the model is given the phase those states were entered from
/// (getters are allowed there; setters are not).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// After fmi2Instantiate or fmi2Reset, before fmi2EnterInitializationMode.
    Instantiated,
    /// Between fmi2EnterInitializationMode and fmi2ExitInitializationMode.
    InitializationMode,
    /// After fmi2ExitInitializationMode, between steps.
    StepComplete,
    /// After fmi2Terminate.
    Terminated,
}

/// An error (or warning) raised by the model.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelError {
    /// Warning, Discard, Error or Fatal.
    pub status: Status,
    /// One of the model's [`Fmi2Model::LOG_CATEGORIES`].
    pub category: &'static str,
    pub message: String,
    /// The call was refused before it changed anything (an argument error,
    /// a saved state that does not fit): fmi2Error, and the instance keeps
    /// its state and stays usable instead of moving to Error.
    pub unchanged: bool,
}

impl ModelError {
    /// A refusal that left the instance as it was: fmi2Error, logged, no
    /// change of the instance's state (FMI 2.0 leaves the state after an
    /// fmi2Error to the FMU; an importer may call the function again with
    /// other arguments).
    pub fn refused(category: &'static str, message: impl Into<String>) -> Self {
        ModelError {
            unchanged: true,
            ..ModelError::error(category, message)
        }
    }
    /// A warning: logged, the call succeeds with fmi2Warning.
    pub fn warning(category: &'static str, message: impl Into<String>) -> Self {
        ModelError {
            status: Status::Warning,
            category,
            message: message.into(),
            unchanged: false,
        }
    }
    /// From fmi2DoStep: the step could not be completed (StepFailed); from a
    /// setter: the value was not taken (fmi2Discard); elsewhere an error.
    pub fn discard(category: &'static str, message: impl Into<String>) -> Self {
        ModelError {
            status: Status::Discard,
            category,
            message: message.into(),
            unchanged: false,
        }
    }
    pub fn error(category: &'static str, message: impl Into<String>) -> Self {
        ModelError {
            status: Status::Error,
            category,
            message: message.into(),
            unchanged: false,
        }
    }
    pub fn fatal(category: &'static str, message: impl Into<String>) -> Self {
        ModelError {
            status: Status::Fatal,
            category,
            message: message.into(),
            unchanged: false,
        }
    }
}

/// Where messages go: the layer's implementation forwards them to the
/// importer's callback, filtered by the categories enabled with
/// fmi2SetDebugLogging, with '%' and '#' escaped.
pub trait Log {
    /// Whether messages of this category currently reach the importer.
    fn enabled(&self, category: &str) -> bool;
    fn log(&self, status: Status, category: &str, message: &str);
}

/// What fmi2Instantiate was told.
#[derive(Debug, Clone)]
pub struct InstanceInfo {
    pub instance_name: String,
    /// fmuResourceLocation decoded to a local directory, if one was given.
    pub resource_dir: Option<PathBuf>,
    pub logging_on: bool,
}

/// A model the layer can export as an FMI 2.0 Co-Simulation FMU.
pub trait Fmi2Model: Sized + Send + 'static {
    /// The modelIdentifier of the modelDescription.
    const MODEL_IDENTIFIER: &'static str;
    /// Log categories declared in the modelDescription (fmi2SetDebugLogging
    /// with no categories enables all of them). Must contain
    /// [`crate::LAYER_LOG_CATEGORIES`], the layer's own; debug builds of the
    /// layer refuse to instantiate otherwise.
    const LOG_CATEGORIES: &'static [&'static str];
    /// A saved state (fmi2GetFMUstate).
    type State: Clone + Send + 'static;

    /// The GUID of the modelDescription; fmi2Instantiate refuses any other.
    fn guid() -> &'static str;

    /// fmi2Instantiate: a fresh instance holding the start values.
    fn instantiate(info: &InstanceInfo, log: &dyn Log) -> Result<Self, ModelError>;
    /// fmi2SetupExperiment.
    fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
        log: &dyn Log,
    ) -> Result<(), ModelError>;
    /// fmi2EnterInitializationMode.
    fn enter_initialization_mode(&mut self, log: &dyn Log) -> Result<(), ModelError>;
    /// fmi2ExitInitializationMode: validate the parameters and build the
    /// simulation.
    fn exit_initialization_mode(&mut self, log: &dyn Log) -> Result<(), ModelError>;
    /// fmi2DoStep from `current_time` to `current_time + h`.
    fn do_step(
        &mut self,
        current_time: f64,
        h: f64,
        no_set_fmu_state_prior: bool,
        log: &dyn Log,
    ) -> Result<(), ModelError>;
    /// fmi2Terminate.
    fn terminate(&mut self, log: &dyn Log) -> Result<(), ModelError>;
    /// fmi2Reset: back to the start values, as after instantiate.
    fn reset(&mut self, log: &dyn Log) -> Result<(), ModelError>;
    /// The communication time reached so far (fmi2LastSuccessfulTime).
    fn time(&self) -> f64;

    fn get_real(&self, vr: ValueRef, phase: Phase) -> Result<f64, ModelError>;
    fn get_integer(&self, vr: ValueRef, phase: Phase) -> Result<i32, ModelError>;
    fn get_boolean(&self, vr: ValueRef, phase: Phase) -> Result<bool, ModelError>;
    /// The returned string must stay valid until the next call on the
    /// instance; the layer copies it into a NUL-terminated buffer it owns.
    fn get_string(&self, vr: ValueRef, phase: Phase) -> Result<String, ModelError>;

    fn set_real(
        &mut self,
        vr: ValueRef,
        value: f64,
        phase: Phase,
        log: &dyn Log,
    ) -> Result<(), ModelError>;
    fn set_integer(
        &mut self,
        vr: ValueRef,
        value: i32,
        phase: Phase,
        log: &dyn Log,
    ) -> Result<(), ModelError>;
    fn set_boolean(
        &mut self,
        vr: ValueRef,
        value: bool,
        phase: Phase,
        log: &dyn Log,
    ) -> Result<(), ModelError>;
    fn set_string(
        &mut self,
        vr: ValueRef,
        value: &str,
        phase: Phase,
        log: &dyn Log,
    ) -> Result<(), ModelError>;

    /// fmi2SetRealInputDerivatives, one entry.
    fn set_real_input_derivative(
        &mut self,
        vr: ValueRef,
        order: i32,
        value: f64,
        phase: Phase,
    ) -> Result<(), ModelError>;
    /// fmi2GetRealOutputDerivatives, one entry.
    fn get_real_output_derivative(&self, vr: ValueRef, order: i32) -> Result<f64, ModelError>;

    /// fmi2GetFMUstate.
    fn get_state(&self) -> Self::State;
    /// fmi2SetFMUstate. May be called in any state but Fatal, with a state
    /// saved in any other phase (e.g. a StepComplete state into an instance
    /// that is only Instantiated, after fmi2DeSerializeFMUstate); the layer
    /// restores its own state machine. An error escalates like a life-cycle
    /// error.
    fn set_state(&mut self, state: &Self::State) -> Result<(), ModelError>;
    /// The model's part of a serialized state; the layer adds a header
    /// (magic, format version, GUID hash, length, checksum) around it.
    fn serialize_state(state: &Self::State) -> Vec<u8>;
    /// The length of [`Fmi2Model::serialize_state`]'s payload, for
    /// fmi2SerializedFMUstateSize; override it to compute the length
    /// without serializing a large state.
    fn serialized_len(state: &Self::State) -> usize {
        Self::serialize_state(state).len()
    }
    /// Whether a saved state may be serialized; checked by
    /// fmi2SerializedFMUstateSize and fmi2SerializeFMUstate, so that a state
    /// deserialization would refuse (one holding NaN, say) is refused when
    /// it is saved, not in another process later. An `Err` is an fmi2Error
    /// that changes nothing.
    fn check_serializable(_state: &Self::State) -> Result<(), ModelError> {
        Ok(())
    }
    /// The inverse of [`Fmi2Model::serialize_state`]; a malformed payload is
    /// an error, never a panic.
    fn deserialize_state(bytes: &[u8]) -> Result<Self::State, ModelError>;
}
