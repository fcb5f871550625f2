//! A tiny co-simulation model exported through `export_fmi2!`: the test
//! fixture of fmi-export (built as target/<profile>/examples/libcounter.so).
//!
//! A first-order lag x' = (u - x) / tau, stepped exactly:
//! x(t + h) = u + (x(t) - u) exp(-h / tau).
//!
//! | vr | type    | name   | causality / variability            |
//! |----|---------|--------|------------------------------------|
//! | 0  | Real    | u      | input                              |
//! | 1  | Real    | x      | output (settable before init: x0)  |
//! | 2  | Real    | tau    | parameter, fixed (refused after init) |
//! | 10 | Integer | steps  | output: steps taken                |
//! | 11 | Integer | mode   | input: what the next step does     |
//! | 20 | Boolean | flag   | input                              |
//! | 30 | String  | label  | parameter                          |
//!
//! `mode`: 0 normal, 1 the next step is discarded, 2 the next step fails
//! (Error), 3 the next step logs a warning containing '%' and '#', 4 the next
//! step is Fatal. Setting `mode` to 666 panics (to test the panic guard).
#![deny(unsafe_op_in_unsafe_fn)]

use fmi_export::{Fmi2Model, InstanceInfo, Log, ModelError, Phase, Status, ValueRef};

pub const GUID: &str = "{8c4e810f-3df3-4a00-8276-176fa3c9f000}";
const CAT: &str = "logCounter";

#[derive(Debug, Clone, PartialEq)]
pub struct CounterState {
    time: f64,
    u: f64,
    x: f64,
    tau: f64,
    du: f64,
    steps: i32,
    mode: i32,
    flag: bool,
    label: String,
}

impl CounterState {
    fn start() -> Self {
        CounterState {
            time: 0.0,
            u: 0.0,
            x: 0.0,
            tau: 1.0,
            du: 0.0,
            steps: 0,
            mode: 0,
            flag: false,
            label: "counter".into(),
        }
    }
}

pub struct Counter {
    s: CounterState,
}

fn unknown(vr: ValueRef, what: &str) -> ModelError {
    ModelError::error(CAT, format!("no {what} variable with value reference {vr}"))
}

impl Fmi2Model for Counter {
    const MODEL_IDENTIFIER: &'static str = "counter";
    const LOG_CATEGORIES: &'static [&'static str] = &[
        "logEvents",
        "logStatusWarning",
        "logStatusError",
        "logStatusFatal",
        "logAll",
        CAT,
    ];
    type State = CounterState;

    fn guid() -> &'static str {
        GUID
    }

    fn instantiate(info: &InstanceInfo, log: &dyn Log) -> Result<Self, ModelError> {
        if info.instance_name == "refuse me" {
            return Err(ModelError::error(CAT, "this instance name is refused"));
        }
        if log.enabled(CAT) {
            log.log(
                Status::Ok,
                CAT,
                &format!("resources at {:?}", info.resource_dir),
            );
        }
        Ok(Counter {
            s: CounterState::start(),
        })
    }

    fn setup_experiment(
        &mut self,
        _tolerance: Option<f64>,
        start_time: f64,
        _stop_time: Option<f64>,
        _log: &dyn Log,
    ) -> Result<(), ModelError> {
        self.s.time = start_time;
        Ok(())
    }

    fn enter_initialization_mode(&mut self, _log: &dyn Log) -> Result<(), ModelError> {
        Ok(())
    }

    fn exit_initialization_mode(&mut self, _log: &dyn Log) -> Result<(), ModelError> {
        if !(self.s.tau.is_finite() && self.s.tau > 0.0) {
            return Err(ModelError::error(
                CAT,
                format!("tau = {} must be > 0", self.s.tau),
            ));
        }
        Ok(())
    }

    fn do_step(
        &mut self,
        current_time: f64,
        h: f64,
        _no_set_fmu_state_prior: bool,
        log: &dyn Log,
    ) -> Result<(), ModelError> {
        let tol = 1e-9 * self.s.time.abs().max(1.0);
        if (current_time - self.s.time).abs() > tol {
            return Err(ModelError::error(
                CAT,
                format!(
                    "currentCommunicationPoint {current_time} is not the time {}",
                    self.s.time
                ),
            ));
        }
        match std::mem::take(&mut self.s.mode) {
            1 => return Err(ModelError::discard(CAT, "step discarded on request")),
            2 => return Err(ModelError::error(CAT, "step failed on request")),
            3 => log.log(Status::Warning, CAT, "100% sure about #r1#"),
            4 => return Err(ModelError::fatal(CAT, "fatal on request")),
            _ => {}
        }
        let a = (-h / self.s.tau).exp();
        self.s.x = self.s.u + (self.s.x - self.s.u) * a;
        self.s.u += self.s.du * h;
        self.s.time = current_time + h;
        self.s.steps += 1;
        Ok(())
    }

    fn terminate(&mut self, _log: &dyn Log) -> Result<(), ModelError> {
        Ok(())
    }

    fn reset(&mut self, _log: &dyn Log) -> Result<(), ModelError> {
        self.s = CounterState::start();
        Ok(())
    }

    fn time(&self) -> f64 {
        self.s.time
    }

    fn get_real(&self, vr: ValueRef, _phase: Phase) -> Result<f64, ModelError> {
        match vr {
            0 => Ok(self.s.u),
            1 => Ok(self.s.x),
            2 => Ok(self.s.tau),
            _ => Err(unknown(vr, "Real")),
        }
    }

    fn get_integer(&self, vr: ValueRef, _phase: Phase) -> Result<i32, ModelError> {
        match vr {
            10 => Ok(self.s.steps),
            11 => Ok(self.s.mode),
            _ => Err(unknown(vr, "Integer")),
        }
    }

    fn get_boolean(&self, vr: ValueRef, _phase: Phase) -> Result<bool, ModelError> {
        match vr {
            20 => Ok(self.s.flag),
            _ => Err(unknown(vr, "Boolean")),
        }
    }

    fn get_string(&self, vr: ValueRef, _phase: Phase) -> Result<String, ModelError> {
        match vr {
            30 => Ok(self.s.label.clone()),
            _ => Err(unknown(vr, "String")),
        }
    }

    fn set_real(
        &mut self,
        vr: ValueRef,
        value: f64,
        phase: Phase,
        _log: &dyn Log,
    ) -> Result<(), ModelError> {
        let before_init = matches!(phase, Phase::Instantiated | Phase::InitializationMode);
        match vr {
            0 if value.is_finite() => self.s.u = value,
            0 => return Err(ModelError::error(CAT, format!("u = {value} is not finite"))),
            1 if before_init => self.s.x = value,
            1 => {
                return Err(ModelError::error(
                    CAT,
                    "x is an output after initialization",
                ))
            }
            2 if before_init => self.s.tau = value,
            2 => return Err(ModelError::error(CAT, "tau is fixed after initialization")),
            _ => return Err(unknown(vr, "Real")),
        }
        Ok(())
    }

    fn set_integer(
        &mut self,
        vr: ValueRef,
        value: i32,
        _phase: Phase,
        _log: &dyn Log,
    ) -> Result<(), ModelError> {
        match vr {
            11 if value == 666 => panic!("mode 666 requested"),
            11 => self.s.mode = value,
            10 => return Err(ModelError::error(CAT, "steps is an output")),
            _ => return Err(unknown(vr, "Integer")),
        }
        Ok(())
    }

    fn set_boolean(
        &mut self,
        vr: ValueRef,
        value: bool,
        _phase: Phase,
        _log: &dyn Log,
    ) -> Result<(), ModelError> {
        match vr {
            20 => self.s.flag = value,
            _ => return Err(unknown(vr, "Boolean")),
        }
        Ok(())
    }

    fn set_string(
        &mut self,
        vr: ValueRef,
        value: &str,
        phase: Phase,
        _log: &dyn Log,
    ) -> Result<(), ModelError> {
        match vr {
            30 if phase == Phase::Instantiated || phase == Phase::InitializationMode => {
                self.s.label = value.to_owned()
            }
            30 => {
                return Err(ModelError::error(
                    CAT,
                    "label is fixed after initialization",
                ))
            }
            _ => return Err(unknown(vr, "String")),
        }
        Ok(())
    }

    fn set_real_input_derivative(
        &mut self,
        vr: ValueRef,
        order: i32,
        value: f64,
        _phase: Phase,
    ) -> Result<(), ModelError> {
        match (vr, order) {
            (0, 1) => self.s.du = value,
            _ => {
                return Err(ModelError::error(
                    CAT,
                    format!("no derivative of order {order} for value reference {vr}"),
                ))
            }
        }
        Ok(())
    }

    fn get_real_output_derivative(&self, vr: ValueRef, order: i32) -> Result<f64, ModelError> {
        match (vr, order) {
            (1, 1) => Ok((self.s.u - self.s.x) / self.s.tau),
            _ => Err(ModelError::error(
                CAT,
                format!("no derivative of order {order} for value reference {vr}"),
            )),
        }
    }

    fn get_state(&self) -> CounterState {
        self.s.clone()
    }

    fn set_state(&mut self, state: &CounterState) -> Result<(), ModelError> {
        self.s = state.clone();
        Ok(())
    }

    fn serialize_state(s: &CounterState) -> Vec<u8> {
        let mut out = Vec::new();
        for v in [s.time, s.u, s.x, s.tau, s.du] {
            out.extend_from_slice(&v.to_le_bytes());
        }
        out.extend_from_slice(&s.steps.to_le_bytes());
        out.extend_from_slice(&s.mode.to_le_bytes());
        out.push(u8::from(s.flag));
        out.extend_from_slice(&(s.label.len() as u32).to_le_bytes());
        out.extend_from_slice(s.label.as_bytes());
        out
    }

    fn deserialize_state(b: &[u8]) -> Result<CounterState, ModelError> {
        const FIXED: usize = 5 * 8 + 2 * 4 + 1 + 4;
        let bad = |why: &str| ModelError::error(CAT, format!("bad counter state: {why}"));
        if b.len() < FIXED {
            return Err(bad("too short"));
        }
        let f = |i: usize| f64::from_le_bytes(b[i * 8..i * 8 + 8].try_into().unwrap());
        let i32_at = |at: usize| i32::from_le_bytes(b[at..at + 4].try_into().unwrap());
        let label_len = u32::from_le_bytes(b[49..53].try_into().unwrap()) as usize;
        if b.len() != FIXED + label_len {
            return Err(bad("wrong payload length"));
        }
        let flag = match b[48] {
            0 => false,
            1 => true,
            _ => return Err(bad("flag is not 0 or 1")),
        };
        let label = std::str::from_utf8(&b[FIXED..])
            .map_err(|_| bad("label is not UTF-8"))?
            .to_owned();
        Ok(CounterState {
            time: f(0),
            u: f(1),
            x: f(2),
            tau: f(3),
            du: f(4),
            steps: i32_at(40),
            mode: i32_at(44),
            flag,
            label,
        })
    }
}

fmi_export::export_fmi2!(Counter);
