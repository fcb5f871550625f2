//! The Transducer model behind the FMI variables of
//! `model_description::transducer`.
//!
//! Parameters are checked against their ranges when set (fmi2Error, the
//! message names the parameter and the range) and once more at
//! fmi2ExitInitializationMode, which builds the [`Circuit`]. The circuit
//! starts at rest.
//!
//! The input: within a step V = u + u' (t - t_c), u the value set with
//! fmi2SetReal and u' the derivative set with fmi2SetRealInputDerivatives
//! (0 until set). After the step `source.voltage` holds the value reached,
//! u + u' h, and the derivative stays as it was until set again, so a
//! master that sets neither continues the line. The same holds for
//! `load.force` and `receive.velocity`.
//!
//! `transducer.mode` chooses the circuit at initialization: 1, the
//! transmitter ([`Circuit`] of the `bvd.*` parameters and
//! `source.resistance`, the load `load.force` x `load.depth`); 2, the
//! receiver ([`Receiver`]: the terminals across `receive.resistance`, the
//! specimen's radiation resistance in the motional branch and its blocked
//! force from `receive.velocity` added to the load).

use fmi_export::{Fmi2Model, InstanceInfo, Log, ModelError, Phase, Status, ValueRef};
use model_description::transducer::{by_vr, guid, mode, vr, LOG_CATEGORIES, MODEL_IDENTIFIER};
use model_description::{Causality, Kind, Variable};

use crate::bvd::{Circuit, Outputs, Params, Receiver, State};

const ERR: &str = "logStatusError";
const CIRCUIT: &str = "logCircuit";

/// A communication point may differ from the FMU's time by this fraction
/// of the step size.
pub const TIME_TOLERANCE: f64 = 1e-6;

/// Everything a saved FMU state holds.
#[derive(Debug, Clone, PartialEq)]
pub struct TransducerState {
    pub params: Params,
    pub initialized: bool,
    pub time: f64,
    /// source.voltage [V] and its derivative [V/s].
    pub input: f64,
    pub input_derivative: f64,
    /// `load.force` [N/m] and its derivative [N/(m s)].
    pub load: f64,
    pub load_derivative: f64,
    /// `load.depth` [m].
    pub depth: f64,
    /// `transducer.mode`: 1 transmit, 2 receive.
    pub mode: i32,
    /// `receive.resistance` [Ohm], `receive.width` [m],
    /// `specimen.impedance` [kg/(m^2 s)].
    pub receive_resistance: f64,
    pub receive_width: f64,
    pub specimen_impedance: f64,
    /// `receive.velocity` [m/s] and its derivative [m/s^2].
    pub velocity: f64,
    pub velocity_derivative: f64,
    /// `source.burstAmplitude` [V], `source.burstFrequency` [Hz],
    /// `source.burstCycles` [1].
    pub burst_amplitude: f64,
    pub burst_frequency: f64,
    pub burst_cycles: f64,
    /// The start time (fmi2SetupExperiment), where the burst starts [s].
    pub start_time: f64,
    /// The internal burst's part of the source voltage at the FMU's time
    /// and its slope (the end of the last step's line) [V, V/s].
    pub burst: (f64, f64),
    pub z: State,
}

impl TransducerState {
    fn start() -> Self {
        use model_description::transducer::defaults as d;
        TransducerState {
            params: Params::default(),
            initialized: false,
            time: 0.0,
            input: 0.0,
            input_derivative: 0.0,
            load: 0.0,
            load_derivative: 0.0,
            depth: d::LOAD_DEPTH,
            mode: d::MODE,
            receive_resistance: d::RECEIVE_RESISTANCE,
            receive_width: d::RECEIVE_WIDTH,
            specimen_impedance: d::SPECIMEN_IMPEDANCE,
            velocity: 0.0,
            velocity_derivative: 0.0,
            burst_amplitude: d::BURST_AMPLITUDE,
            burst_frequency: d::BURST_FREQUENCY,
            burst_cycles: d::BURST_CYCLES,
            start_time: 0.0,
            burst: (0.0, 0.0),
            z: [0.0; 3],
        }
    }
}

/// One instance.
pub struct Transducer {
    s: TransducerState,
    /// Built at fmi2ExitInitializationMode (and by fmi2SetFMUstate).
    circuit: Option<Circuit>,
}

fn error(message: String) -> ModelError {
    ModelError::error(ERR, message)
}

fn no_variable(kind: Kind, r: ValueRef) -> ModelError {
    error(format!(
        "unknown value reference {r} for a {kind:?} variable"
    ))
}

impl Transducer {
    fn variable(kind: Kind, r: ValueRef) -> Result<&'static Variable, ModelError> {
        by_vr(kind, r).ok_or_else(|| no_variable(kind, r))
    }

    /// The value of `v` must be finite and within its [min, max].
    fn check_range(v: &Variable, x: f64) -> Result<(), ModelError> {
        let lo = v.min.unwrap_or(f64::NEG_INFINITY);
        let hi = v.max.unwrap_or(f64::INFINITY);
        if x.is_finite() && x >= lo && x <= hi {
            return Ok(());
        }
        let unit = v.unit.unwrap_or("");
        if v.kind == Kind::Integer {
            return Err(error(format!(
                "'{}' = {x} is out of range: allowed range [{lo}, {hi}]",
                v.name
            )));
        }
        Err(error(if v.min.is_some() || v.max.is_some() {
            format!(
                "'{}' = {x} {unit} is out of range: allowed range [{lo:e}, {hi:e}] {unit}",
                v.name
            )
        } else {
            format!("'{}' = {x} {unit}: must be finite", v.name)
        }))
    }

    fn param_slot(&mut self, r: ValueRef) -> Option<&mut f64> {
        let p = &mut self.s.params;
        Some(match r {
            vr::SOURCE_RESISTANCE => &mut p.rs,
            vr::BVD_C0 => &mut p.c0,
            vr::BVD_R1 => &mut p.r1,
            vr::BVD_L1 => &mut p.l1,
            vr::BVD_C1 => &mut p.c1,
            vr::BVD_FORCE_FACTOR => &mut p.n,
            vr::LOAD_DEPTH => &mut self.s.depth,
            vr::RECEIVE_RESISTANCE => &mut self.s.receive_resistance,
            vr::RECEIVE_WIDTH => &mut self.s.receive_width,
            vr::SPECIMEN_IMPEDANCE => &mut self.s.specimen_impedance,
            vr::SOURCE_BURST_AMPLITUDE => &mut self.s.burst_amplitude,
            vr::SOURCE_BURST_FREQUENCY => &mut self.s.burst_frequency,
            vr::SOURCE_BURST_CYCLES => &mut self.s.burst_cycles,
            _ => return None,
        })
    }

    fn param_values(s: &TransducerState) -> [(ValueRef, f64); 13] {
        let p = &s.params;
        [
            (vr::SOURCE_RESISTANCE, p.rs),
            (vr::BVD_C0, p.c0),
            (vr::BVD_R1, p.r1),
            (vr::BVD_L1, p.l1),
            (vr::BVD_C1, p.c1),
            (vr::BVD_FORCE_FACTOR, p.n),
            (vr::LOAD_DEPTH, s.depth),
            (vr::RECEIVE_RESISTANCE, s.receive_resistance),
            (vr::RECEIVE_WIDTH, s.receive_width),
            (vr::SPECIMEN_IMPEDANCE, s.specimen_impedance),
            (vr::SOURCE_BURST_AMPLITUDE, s.burst_amplitude),
            (vr::SOURCE_BURST_FREQUENCY, s.burst_frequency),
            (vr::SOURCE_BURST_CYCLES, s.burst_cycles),
        ]
    }

    /// The internal tone burst at `t` [s] since the start: A sin(w t) and
    /// its derivative for 0 <= t <= n / f, else 0.
    fn burst_at(s: &TransducerState, t: f64) -> (f64, f64) {
        let (a, f) = (s.burst_amplitude, s.burst_frequency);
        if a == 0.0 || t < 0.0 || t > s.burst_cycles / f {
            return (0.0, 0.0);
        }
        let w = 2.0 * std::f64::consts::PI * f;
        (a * (w * t).sin(), a * w * (w * t).cos())
    }

    /// The source voltage and its slope at the FMU's time: source.voltage
    /// with the internal burst's line added (nothing added without one,
    /// so that the source is source.voltage bit for bit).
    fn source(&self) -> (f64, f64) {
        if self.s.burst_amplitude == 0.0 {
            return (self.s.input, self.s.input_derivative);
        }
        (
            self.s.input + self.s.burst.0,
            self.s.input_derivative + self.s.burst.1,
        )
    }

    /// The receiver of the parameters in `s` (used in receive mode).
    fn receiver(s: &TransducerState) -> Receiver {
        Receiver {
            params: s.params,
            rl: s.receive_resistance,
            za: s.specimen_impedance * s.receive_width * s.depth,
        }
    }

    /// The circuit `transducer.mode` chooses.
    fn build(s: &TransducerState) -> Circuit {
        if s.mode == mode::RECEIVE {
            Circuit::new(Self::receiver(s).circuit_params())
        } else {
            Circuit::new(s.params)
        }
    }

    /// The load force on the face [N] and its derivative [N/s]: load.force
    /// x load.depth, in receive mode with the specimen's blocked force
    /// -Z_s A v_f added (its radiation resistance is in the circuit).
    fn load(&self) -> (f64, f64) {
        let (f, df) = (
            self.s.load * self.s.depth,
            self.s.load_derivative * self.s.depth,
        );
        if self.s.mode == mode::RECEIVE {
            let r = Self::receiver(&self.s);
            (
                f + r.load(self.s.velocity),
                df + r.load(self.s.velocity_derivative),
            )
        } else {
            (f, df)
        }
    }

    fn outputs(&self) -> Outputs {
        let circuit;
        let c = match &self.circuit {
            Some(c) => c,
            None => {
                circuit = Self::build(&self.s);
                &circuit
            }
        };
        let (u, du) = self.source();
        c.outputs_loaded(&self.s.z, u, du, self.load().0)
    }
}

impl Fmi2Model for Transducer {
    const MODEL_IDENTIFIER: &'static str = MODEL_IDENTIFIER;
    const LOG_CATEGORIES: &'static [&'static str] = LOG_CATEGORIES;
    type State = TransducerState;

    fn guid() -> &'static str {
        guid()
    }

    fn instantiate(_info: &InstanceInfo, _log: &dyn Log) -> Result<Self, ModelError> {
        Ok(Transducer {
            s: TransducerState::start(),
            circuit: None,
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
        self.s.start_time = start_time;
        Ok(())
    }

    fn enter_initialization_mode(&mut self, _log: &dyn Log) -> Result<(), ModelError> {
        Ok(())
    }

    fn exit_initialization_mode(&mut self, log: &dyn Log) -> Result<(), ModelError> {
        for (r, x) in Self::param_values(&self.s) {
            Self::check_range(Self::variable(Kind::Real, r)?, x)?;
        }
        Self::check_range(
            Self::variable(Kind::Integer, vr::TRANSDUCER_MODE)?,
            f64::from(self.s.mode),
        )?;
        let p = self.s.params;
        if log.enabled(CIRCUIT) {
            let tau = if p.rs > 0.0 {
                format!("{:.4e} s", p.rs * p.c0)
            } else {
                "0 (ideal source)".to_string()
            };
            log.log(
                Status::Ok,
                CIRCUIT,
                &format!(
                    "f_s = {:.6e} Hz, f_p = {:.6e} Hz, Q = {:.4}, motional decay time 2 L1/R1 = {:.4e} s, Rs C0 = {tau}",
                    p.series_resonance(),
                    p.parallel_resonance(),
                    p.quality_factor(),
                    2.0 * p.l1 / p.r1
                ),
            );
            if self.s.mode == mode::RECEIVE {
                let r = Self::receiver(&self.s);
                let c = r.circuit_params();
                log.log(
                    Status::Ok,
                    CIRCUIT,
                    &format!(
                        "receive mode: Z_s A = {:.4e} N s/m, radiation resistance Z_s A / N^2 = {:.4e} Ohm, loaded Q = {:.4}, loaded decay time 2 L1/(R1 + Z_s A/N^2) = {:.4e} s, R_L C0 = {:.4e} s",
                        r.za,
                        r.radiation_resistance(),
                        c.quality_factor(),
                        2.0 * c.l1 / c.r1,
                        r.rl * p.c0
                    ),
                );
            }
        }
        self.circuit = Some(Self::build(&self.s));
        self.s.burst = Self::burst_at(&self.s, self.s.time - self.s.start_time);
        self.s.initialized = true;
        Ok(())
    }

    fn do_step(
        &mut self,
        current_time: f64,
        h: f64,
        _no_set_fmu_state_prior: bool,
        _log: &dyn Log,
    ) -> Result<(), ModelError> {
        if (current_time - self.s.time).abs() > TIME_TOLERANCE * h {
            return Err(error(format!(
                "fmi2DoStep: currentCommunicationPoint {current_time:e} s is not the FMU's time {:e} s",
                self.s.time
            )));
        }
        if self.circuit.is_none() {
            return Err(error("fmi2DoStep before initialization".into()));
        }
        let (u, du) = (self.s.input, self.s.input_derivative);
        let (f, df) = self.load();
        let (b, db) = Self::burst_at(&self.s, current_time - self.s.start_time);
        let (us, dus) = if self.s.burst_amplitude == 0.0 {
            (u, du)
        } else {
            (u + b, du + db)
        };
        let circuit = self.circuit.as_mut().expect("checked above");
        circuit.step_loaded(&mut self.s.z, us, dus, f, df, h);
        self.s.input = u + du * h;
        self.s.burst = (b + db * h, db);
        self.s.load += self.s.load_derivative * h;
        self.s.velocity += self.s.velocity_derivative * h;
        self.s.time = current_time + h;
        Ok(())
    }

    fn terminate(&mut self, _log: &dyn Log) -> Result<(), ModelError> {
        Ok(())
    }

    fn reset(&mut self, _log: &dyn Log) -> Result<(), ModelError> {
        self.s = TransducerState::start();
        self.circuit = None;
        Ok(())
    }

    fn time(&self) -> f64 {
        self.s.time
    }

    fn get_real(&self, r: ValueRef, _phase: Phase) -> Result<f64, ModelError> {
        let p = &self.s.params;
        Ok(match r {
            vr::SOURCE_VOLTAGE => self.s.input,
            vr::LOAD_FORCE => self.s.load,
            vr::RECEIVE_VELOCITY => self.s.velocity,
            vr::FACE_X => self.outputs().x,
            vr::FACE_V => self.outputs().v,
            vr::FACE_U3 => -self.outputs().x,
            vr::SOURCE_CURRENT => self.outputs().source_current,
            vr::BVD_VOLTAGE => self.outputs().terminal_voltage,
            vr::BVD_MOTIONAL_CURRENT => self.outputs().motional_current,
            vr::BVD_SERIES_RESONANCE => p.series_resonance(),
            vr::BVD_PARALLEL_RESONANCE => p.parallel_resonance(),
            vr::BVD_QUALITY_FACTOR => p.quality_factor(),
            vr::RECEIVE_RADIATION_RESISTANCE => Self::receiver(&self.s).radiation_resistance(),
            _ => {
                let p = Self::param_values(&self.s);
                match p.iter().find(|(v, _)| *v == r) {
                    Some((_, x)) => *x,
                    None => return Err(no_variable(Kind::Real, r)),
                }
            }
        })
    }

    fn get_integer(&self, r: ValueRef, _phase: Phase) -> Result<i32, ModelError> {
        match r {
            vr::TRANSDUCER_MODE => Ok(self.s.mode),
            _ => Err(no_variable(Kind::Integer, r)),
        }
    }

    fn get_boolean(&self, r: ValueRef, _phase: Phase) -> Result<bool, ModelError> {
        Err(no_variable(Kind::Boolean, r))
    }

    fn get_string(&self, r: ValueRef, _phase: Phase) -> Result<String, ModelError> {
        Err(no_variable(Kind::String, r))
    }

    fn set_real(
        &mut self,
        r: ValueRef,
        value: f64,
        phase: Phase,
        _log: &dyn Log,
    ) -> Result<(), ModelError> {
        let v = Self::variable(Kind::Real, r)?;
        match v.causality {
            Causality::Input => {
                if phase == Phase::Terminated {
                    return Err(error(format!(
                        "'{}' cannot be set after fmi2Terminate",
                        v.name
                    )));
                }
                Self::check_range(v, value)?;
                match r {
                    vr::LOAD_FORCE => self.s.load = value,
                    vr::RECEIVE_VELOCITY => self.s.velocity = value,
                    _ => self.s.input = value,
                }
                Ok(())
            }
            Causality::Parameter => {
                if !matches!(phase, Phase::Instantiated | Phase::InitializationMode) {
                    return Err(error(format!(
                        "'{}' is a fixed parameter: it can be set only before fmi2ExitInitializationMode (now {phase:?})",
                        v.name
                    )));
                }
                Self::check_range(v, value)?;
                *self.param_slot(r).expect("every Real parameter has a slot") = value;
                Ok(())
            }
            _ => Err(error(format!(
                "'{}' is computed by the FMU and cannot be set",
                v.name
            ))),
        }
    }

    fn set_integer(
        &mut self,
        r: ValueRef,
        value: i32,
        phase: Phase,
        _log: &dyn Log,
    ) -> Result<(), ModelError> {
        let v = Self::variable(Kind::Integer, r)?;
        if !matches!(phase, Phase::Instantiated | Phase::InitializationMode) {
            return Err(error(format!(
                "'{}' is a fixed parameter: it can be set only before fmi2ExitInitializationMode (now {phase:?})",
                v.name
            )));
        }
        Self::check_range(v, f64::from(value))?;
        self.s.mode = value;
        Ok(())
    }

    fn set_boolean(
        &mut self,
        r: ValueRef,
        _value: bool,
        _phase: Phase,
        _log: &dyn Log,
    ) -> Result<(), ModelError> {
        Err(no_variable(Kind::Boolean, r))
    }

    fn set_string(
        &mut self,
        r: ValueRef,
        _value: &str,
        _phase: Phase,
        _log: &dyn Log,
    ) -> Result<(), ModelError> {
        Err(no_variable(Kind::String, r))
    }

    fn set_real_input_derivative(
        &mut self,
        r: ValueRef,
        order: i32,
        value: f64,
        phase: Phase,
    ) -> Result<(), ModelError> {
        let name = match r {
            vr::SOURCE_VOLTAGE => "source.voltage",
            vr::LOAD_FORCE => "load.force",
            vr::RECEIVE_VELOCITY => "receive.velocity",
            _ => {
                return Err(error(format!(
                    "fmi2SetRealInputDerivatives: value reference {r} is not an input (source.voltage, vr {}; load.force, vr {}; receive.velocity, vr {})",
                    vr::SOURCE_VOLTAGE,
                    vr::LOAD_FORCE,
                    vr::RECEIVE_VELOCITY
                )))
            }
        };
        if order != 1 {
            return Err(error(format!(
                "fmi2SetRealInputDerivatives: order {order} for '{name}'; only order 1 is supported"
            )));
        }
        if !value.is_finite() {
            return Err(error(format!(
                "fmi2SetRealInputDerivatives: the derivative of '{name}' = {value}: must be finite"
            )));
        }
        if phase == Phase::Terminated {
            return Err(error(
                "fmi2SetRealInputDerivatives after fmi2Terminate".into(),
            ));
        }
        match r {
            vr::LOAD_FORCE => self.s.load_derivative = value,
            vr::RECEIVE_VELOCITY => self.s.velocity_derivative = value,
            _ => self.s.input_derivative = value,
        }
        Ok(())
    }

    fn get_real_output_derivative(&self, r: ValueRef, order: i32) -> Result<f64, ModelError> {
        if order != 1 {
            return Err(error(format!(
                "fmi2GetRealOutputDerivatives: order {order} (vr {r}); only order 1 is provided (maxOutputDerivativeOrder = 1)"
            )));
        }
        let o = self.outputs();
        match r {
            vr::FACE_X => Ok(o.v),
            vr::FACE_V => Ok(o.a),
            vr::FACE_U3 => Ok(-o.v),
            _ => Err(error(format!(
                "fmi2GetRealOutputDerivatives: value reference {r}: derivatives are provided for face.x (vr {}), face.v (vr {}) and face.u3 (vr {})",
                vr::FACE_X,
                vr::FACE_V,
                vr::FACE_U3
            ))),
        }
    }

    fn get_state(&self) -> TransducerState {
        self.s.clone()
    }

    fn set_state(&mut self, state: &TransducerState) -> Result<(), ModelError> {
        self.s = state.clone();
        self.circuit = state.initialized.then(|| Self::build(state));
        Ok(())
    }

    fn serialize_state(s: &TransducerState) -> Vec<u8> {
        let p = &s.params;
        let mut out = Vec::with_capacity(SERIAL_LEN);
        for x in [
            p.rs,
            p.c0,
            p.r1,
            p.l1,
            p.c1,
            p.n,
            s.time,
            s.input,
            s.input_derivative,
            s.load,
            s.load_derivative,
            s.depth,
            s.receive_resistance,
            s.receive_width,
            s.specimen_impedance,
            s.velocity,
            s.velocity_derivative,
            s.burst_amplitude,
            s.burst_frequency,
            s.burst_cycles,
            s.start_time,
            s.burst.0,
            s.burst.1,
            s.z[0],
            s.z[1],
            s.z[2],
        ] {
            out.extend_from_slice(&x.to_le_bytes());
        }
        out.extend_from_slice(&s.mode.to_le_bytes());
        out.push(u8::from(s.initialized));
        out
    }

    fn deserialize_state(b: &[u8]) -> Result<TransducerState, ModelError> {
        if b.len() != SERIAL_LEN {
            return Err(error(format!(
                "bad Transducer state: {} bytes, expected {SERIAL_LEN}",
                b.len()
            )));
        }
        let f = |i: usize| f64::from_le_bytes(b[i * 8..i * 8 + 8].try_into().expect("8 bytes"));
        let initialized = match b[SERIAL_LEN - 1] {
            0 => false,
            1 => true,
            x => return Err(error(format!("bad Transducer state: flag {x}"))),
        };
        let s = TransducerState {
            params: Params {
                rs: f(0),
                c0: f(1),
                r1: f(2),
                l1: f(3),
                c1: f(4),
                n: f(5),
            },
            initialized,
            time: f(6),
            input: f(7),
            input_derivative: f(8),
            load: f(9),
            load_derivative: f(10),
            depth: f(11),
            receive_resistance: f(12),
            receive_width: f(13),
            specimen_impedance: f(14),
            velocity: f(15),
            velocity_derivative: f(16),
            burst_amplitude: f(17),
            burst_frequency: f(18),
            burst_cycles: f(19),
            start_time: f(20),
            burst: (f(21), f(22)),
            z: [f(23), f(24), f(25)],
            mode: i32::from_le_bytes(b[208..212].try_into().expect("4 bytes")),
        };
        for (r, x) in Self::param_values(&s) {
            Self::check_range(Self::variable(Kind::Real, r)?, x)?;
        }
        Self::check_range(
            Self::variable(Kind::Integer, vr::TRANSDUCER_MODE)?,
            f64::from(s.mode),
        )?;
        Ok(s)
    }
}

/// Twenty-six f64, the mode (i32) and the initialized flag.
const SERIAL_LEN: usize = 26 * 8 + 4 + 1;
