//! The MpsCrack model: the engine behind the FMI 2.0 variables of the
//! model-description crate.
//!
//! Parameters are held in a [`Scene`] (the FMU's parameter names are the
//! scene's); the [`Simulation`] is built at fmi2ExitInitializationMode. A
//! `scene.file` gives a base scene; every parameter the importer sets
//! explicitly overrides the file's value.

pub use super::blob::MpsCrackState;
use super::blob::{self, layout_fingerprint, Header, SimHeader, ENGINE_VERSION, STATE_SCHEMA};
use crate::engine::resolve::Resolved;
use crate::engine::scene::{Value, MAX_DRIVE_FRACTION};
use crate::engine::solver::{Outputs, State as SimState};
use crate::engine::{EngineError, Scene, Simulation};
use fmi_export::{Fmi2Model, InstanceInfo, Log, ModelError, Phase, Status, ValueRef};
use model_description::{by_vr, vr, Causality, Kind, Variability, Variable};
use std::cell::RefCell;
use std::path::PathBuf;

pub(super) const ERR: &str = "logStatusError";
const ADVICE: &str = "logAdvice";
const PROGRESS: &str = "logProgress";
const SCENE: &str = "logScene";

/// More particle updates than this in one fmi2DoStep are refused: a guard
/// against a step size given in the wrong unit hanging the importer. 1e11
/// updates take 2.5 to 17 minutes at the 100 to 660 million updates per
/// second measured (docs/performance.md). A step counts its particles plus
/// [`STEP_OVERHEAD`], so that small scenes are bounded in time too.
pub const MAX_UPDATES_PER_DO_STEP: f64 = 1.0e11;

/// The fixed cost of one internal step in particle updates: about 0.2 ms a
/// step that does not scale with the particles (measured through fmpy at
/// 5,151 and 80,601 particles, issue 21), some 10,000 updates at the bulk
/// rate.
pub const STEP_OVERHEAD: f64 = 1.0e4;

/// A call of at least this many particle updates logs its progress
/// (logProgress) every tenth of it.
const PROGRESS_UPDATES: f64 = 2.0e9;

/// Communication points may differ from the FMU's time by this fraction of
/// the internal time step.
pub const TIME_TOLERANCE: f64 = 1e-3;

/// One FMU instance.
pub struct MpsCrack {
    resource_dir: Option<PathBuf>,
    /// Parameters as set (over the scene file at initialization).
    scene: Scene,
    /// Names of the parameters set explicitly.
    explicit: Vec<&'static str>,
    scene_file: String,
    sim: Option<Simulation>,
    start_time: f64,
    stop_time: Option<f64>,
    time: f64,
    /// drive.amplitude and its first derivative for the next step.
    input: f64,
    input_derivative: f64,
    outputs: Outputs,
    /// Before fmi2ExitInitializationMode: the simulation built from the
    /// parameters set so far, when a calculated parameter was read (FMI 2.0
    /// lets an importer read them in Initialization Mode; libcosim reads
    /// every variable there). exitInit takes it when nothing changed since.
    prepared: RefCell<Option<Prepared>>,
}

/// A simulation built ahead of fmi2ExitInitializationMode, with what it was
/// built from.
struct Prepared {
    scene: Scene,
    start_time: f64,
    sim: Simulation,
}

impl Prepared {
    /// Whether it is the simulation of `scene` from `start_time`.
    fn fits(&self, scene: &Scene, start_time: f64) -> bool {
        self.scene == *scene && self.start_time == start_time
    }
}

/// A saved instance.
fn engine_error(e: EngineError) -> ModelError {
    ModelError::error(ERR, e.to_string())
}

impl MpsCrack {
    /// The scene the simulation is built from: the effective scene with
    /// the drive amplitude as set.
    fn build_scene(&self) -> Result<Scene, ModelError> {
        let mut scene = self.effective_scene()?;
        scene.drive.amplitude = self.input;
        Ok(scene)
    }

    /// `f` of the simulation the parameters set so far build (before
    /// fmi2ExitInitializationMode): built on the first call and again
    /// whenever the scene or the start time changed since.
    fn with_prepared<R>(&self, f: impl FnOnce(&Simulation) -> R) -> Result<R, ModelError> {
        let scene = self.build_scene()?;
        let mut slot = self.prepared.borrow_mut();
        let p = match slot.take().filter(|p| p.fits(&scene, self.start_time)) {
            Some(p) => p,
            None => Prepared {
                sim: Simulation::new(&scene, self.start_time).map_err(engine_error)?,
                scene,
                start_time: self.start_time,
            },
        };
        Ok(f(&slot.insert(p).sim))
    }

    /// `f` of the running simulation, or before fmi2ExitInitializationMode
    /// of the one the parameters set so far build.
    fn with_simulation<R>(&self, f: impl FnOnce(&Simulation) -> R) -> Result<R, ModelError> {
        match &self.sim {
            Some(s) => Ok(f(s)),
            None => self.with_prepared(f),
        }
    }

    fn variable(kind: Kind, r: ValueRef) -> Result<&'static Variable, ModelError> {
        by_vr(kind, r).ok_or_else(|| {
            ModelError::error(
                ERR,
                format!("unknown value reference {r} for a {kind:?} variable"),
            )
        })
    }

    /// Whether `v` may be set in `phase`; the error names the variable.
    fn check_settable(v: &Variable, phase: Phase) -> Result<(), ModelError> {
        let ok = match (v.causality, v.variability) {
            (Causality::Input, _) => phase != Phase::Terminated,
            (Causality::Parameter, Variability::Fixed) => {
                matches!(phase, Phase::Instantiated | Phase::InitializationMode)
            }
            (Causality::Parameter, Variability::Tunable) => phase != Phase::Terminated,
            _ => false,
        };
        if ok {
            return Ok(());
        }
        let why = match v.causality {
            Causality::Output | Causality::CalculatedParameter => {
                "is computed by the FMU and cannot be set".to_string()
            }
            _ => format!(
                "is a fixed parameter: it can be set only before fmi2ExitInitializationMode (now {phase:?})"
            ),
        };
        Err(ModelError::error(ERR, format!("'{}' {why}", v.name)))
    }

    fn check_range(v: &Variable, x: f64) -> Result<(), ModelError> {
        // The dimensionless unit "1" is not printed ("= 10 1" reads badly).
        let unit = v
            .unit
            .filter(|u| *u != "1")
            .map(|u| format!(" {u}"))
            .unwrap_or_default();
        let lo = v.min.unwrap_or(f64::NEG_INFINITY);
        let hi = v.max.unwrap_or(f64::INFINITY);
        if !x.is_finite() {
            let range = if v.min.is_some() || v.max.is_some() {
                format!(" in the allowed range [{lo}, {hi}]{unit}")
            } else {
                String::new()
            };
            return Err(ModelError::error(
                ERR,
                format!("'{}' = {x}: must be a finite number{range}", v.name),
            ));
        }
        match v.outside(x) {
            Some(why) => Err(ModelError::error(ERR, format!("'{}' = {why}", v.name))),
            None => Ok(()),
        }
    }

    fn set_value(&mut self, v: &'static Variable, value: Value) -> Result<(), ModelError> {
        self.scene
            .set(v.name, value)
            .map_err(|e| ModelError::error(ERR, format!("'{}': {}", e.field, e.message)))?;
        if !self.explicit.contains(&v.name) {
            self.explicit.push(v.name);
        }
        Ok(())
    }

    /// The scene to build: the scene file (if any) with the explicitly set
    /// parameters over it.
    fn effective_scene(&self) -> Result<Scene, ModelError> {
        if self.scene_file.is_empty() {
            return Ok(self.scene.clone());
        }
        let mut path = PathBuf::from(&self.scene_file);
        if path.is_relative() {
            match &self.resource_dir {
                Some(dir) => path = dir.join(path),
                None => {
                    return Err(ModelError::error(
                        ERR,
                        format!(
                            "'scene.file' = '{}' is relative but the importer gave no fmuResourceLocation",
                            self.scene_file
                        ),
                    ))
                }
            }
        }
        let mut s = Scene::from_file(&path)
            .map_err(|e| ModelError::error(ERR, format!("'scene.file': {e}")))?;
        for &name in &self.explicit {
            if let Some(v) = self.scene.get(name) {
                s.set(name, v)
                    .map_err(|e| ModelError::error(ERR, e.to_string()))?;
            }
        }
        Ok(s)
    }

    pub(super) fn fresh(resource_dir: Option<PathBuf>) -> Self {
        MpsCrack {
            resource_dir,
            scene: Scene::default(),
            explicit: Vec::new(),
            scene_file: String::new(),
            sim: None,
            start_time: 0.0,
            stop_time: None,
            time: 0.0,
            input: Scene::default().drive.amplitude,
            input_derivative: 0.0,
            outputs: Outputs::default(),
            prepared: RefCell::new(None),
        }
    }

    /// fmi2SetFMUstate: builds what the state needs aside and changes the
    /// instance only once everything fits.
    fn restore(&mut self, st: &MpsCrackState) -> Result<(), ModelError> {
        let h = &st.header;
        let explicit: Vec<&'static str> = h
            .explicit
            .iter()
            .filter_map(|n| model_description::by_name(n).map(|v| v.name))
            .collect();
        // Nothing of the instance changes until the saved state fits: a
        // simulation of another scene is built aside, and
        // Simulation::restore checks every length (particles, contact
        // pairs) and the drive mode before it writes.
        let replacement = match (&h.sim, &st.sim) {
            (Some(sh), Some(ss)) => match self.sim.as_mut() {
                // The same requested scene builds the same simulation.
                Some(sim) if self.scene == h.scene => {
                    sim.restore(ss).map_err(engine_error)?;
                    None
                }
                _ => {
                    // The saved spacing is the resolved one: no dispersion
                    // measurement for an automatic spacing.
                    let mut scene = h.scene.clone();
                    scene.mesh.spacing = sh.spacing;
                    let resolved = Resolved {
                        scene,
                        notes: Vec::new(),
                    };
                    let mut sim = Simulation::from_resolved(&resolved, ss.t_start, true)
                        .map_err(engine_error)?;
                    sim.restore(ss).map_err(engine_error)?;
                    Some(Some(sim))
                }
            },
            _ => Some(None),
        };
        if let Some(sim) = replacement {
            self.sim = sim;
        }
        self.prepared.replace(None);
        self.scene = h.scene.clone();
        self.explicit = explicit;
        self.scene_file = h.scene_file.clone();
        self.start_time = h.start_time;
        self.stop_time = h.stop_time;
        self.time = h.time;
        self.input = h.input;
        self.input_derivative = h.input_derivative;
        self.outputs = h.outputs;
        Ok(())
    }

    /// The header of a saved state whose simulation state is `st` (taken
    /// once by the caller: it copies every field).
    pub(super) fn header(&self, st: Option<&SimState>) -> Header {
        Header {
            engine: ENGINE_VERSION.to_string(),
            schema: STATE_SCHEMA,
            layout: layout_fingerprint(),
            scene: self.scene.clone(),
            explicit: self.explicit.iter().map(|s| s.to_string()).collect(),
            scene_file: self.scene_file.clone(),
            start_time: self.start_time,
            stop_time: self.stop_time,
            time: self.time,
            input: self.input,
            input_derivative: self.input_derivative,
            outputs: self.outputs,
            sim: self.sim.as_ref().zip(st).map(|(s, st)| SimHeader {
                spacing: s.lattice().l0,
                step: st.step,
                t_start: st.t_start,
                prev: st.prev,
                cur: st.cur,
                drive: st.drive,
                particles: s.particles(),
                slip: st.slip.clone(),
                dissipated: st.dissipated,
                harmonics: st.harmonics,
            }),
        }
    }
}

impl Fmi2Model for MpsCrack {
    const MODEL_IDENTIFIER: &'static str = model_description::MODEL_IDENTIFIER;
    const LOG_CATEGORIES: &'static [&'static str] = model_description::LOG_CATEGORIES;
    type State = MpsCrackState;

    fn guid() -> &'static str {
        model_description::guid()
    }

    fn instantiate(info: &InstanceInfo, _log: &dyn Log) -> Result<Self, ModelError> {
        Ok(MpsCrack::fresh(info.resource_dir.clone()))
    }

    fn setup_experiment(
        &mut self,
        _tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
        _log: &dyn Log,
    ) -> Result<(), ModelError> {
        if !start_time.is_finite() {
            return Err(ModelError::error(
                ERR,
                format!("startTime = {start_time}: must be finite"),
            ));
        }
        if let Some(stop) = stop_time {
            if stop.is_nan() || stop < start_time {
                return Err(ModelError::error(
                    ERR,
                    format!("stopTime = {stop} s must not be before startTime = {start_time} s"),
                ));
            }
        }
        self.start_time = start_time;
        self.stop_time = stop_time;
        self.time = start_time;
        Ok(())
    }

    fn enter_initialization_mode(&mut self, _log: &dyn Log) -> Result<(), ModelError> {
        Ok(())
    }

    fn exit_initialization_mode(&mut self, log: &dyn Log) -> Result<(), ModelError> {
        let scene = self.build_scene()?;
        let prepared = self
            .prepared
            .take()
            .filter(|p| p.fits(&scene, self.start_time));
        let mut sim = match prepared {
            Some(p) => p.sim,
            None => Simulation::new(&scene, self.start_time).map_err(engine_error)?,
        };
        // Advice changes nothing the user asked for: logged with fmi2OK
        // (OMSimulator takes any other status of exitInit for a failure).
        for w in sim.advice() {
            log.log(Status::Ok, ADVICE, w);
        }
        for n in sim.notes() {
            log.log(Status::Ok, SCENE, n);
        }
        if log.enabled(SCENE) {
            let faces = sim.faces().map_or(0, |f| f.pairs.len());
            log.log(
                Status::Ok,
                SCENE,
                &format!(
                    "{} x {} = {} particles (l0 = {} m), dt = {:.4e} s (stability limit {:.4e} s), crack: {}, {} face pairs, drive: {:?}, state in {} precision",
                    sim.lattice().nx,
                    sim.lattice().nz,
                    sim.particles(),
                    sim.lattice().l0,
                    sim.dt(),
                    sim.stability_limit(),
                    if scene.crack.enabled { "yes" } else { "no" },
                    faces,
                    scene.drive.mode,
                    if sim.single_precision() { "single" } else { "double" }
                ),
            );
            log.log(Status::Ok, SCENE, sim.threads_note());
        }
        sim.set_input(self.input, 0.0, self.start_time);
        self.outputs = sim.outputs_at(self.start_time);
        self.scene = scene;
        self.sim = Some(sim);
        self.time = self.start_time;
        Ok(())
    }

    fn do_step(
        &mut self,
        current_time: f64,
        h: f64,
        _no_set_fmu_state_prior: bool,
        log: &dyn Log,
    ) -> Result<(), ModelError> {
        // Every refusal before the first internal step leaves the instance
        // as it was (fmi2Error, the instance usable).
        let Some(sim) = self.sim.as_mut() else {
            return Err(ModelError::refused(
                ERR,
                "fmi2DoStep before the simulation was built",
            ));
        };
        let dt = sim.dt();
        let tol = TIME_TOLERANCE * dt;
        if (current_time - self.time).abs() > tol {
            return Err(ModelError::refused(
                ERR,
                format!(
                    "currentCommunicationPoint = {current_time:.12e} s differs from the FMU time {:.12e} s by more than {tol:.3e} s (1e-3 of the internal step)",
                    self.time
                ),
            ));
        }
        let t_end = self.time + h;
        if let Some(stop) = self.stop_time {
            if t_end > stop + tol {
                return Err(ModelError::refused(
                    ERR,
                    format!("the step to {t_end:.6e} s passes stopTime = {stop:.6e} s"),
                ));
            }
        }
        let steps = h / dt;
        let particles = sim.particles() as f64;
        let updates = steps * (particles + STEP_OVERHEAD);
        if updates > MAX_UPDATES_PER_DO_STEP {
            return Err(ModelError::refused(
                ERR,
                format!(
                    "h = {h:e} s is {steps:.3e} internal steps of {dt:.4e} s over {particles} particles, {updates:.3e} particle updates (with {STEP_OVERHEAD:e} a step for its fixed cost), more than the {MAX_UPDATES_PER_DO_STEP:e} one call may take; use communication steps of at most {:.4e} s",
                    MAX_UPDATES_PER_DO_STEP / (particles + STEP_OVERHEAD) * dt
                ),
            ));
        }
        sim.set_input(self.input, self.input_derivative, self.time);
        let long = updates >= PROGRESS_UPDATES && log.enabled(PROGRESS);
        let mut next = 0.1;
        let from = self.time;
        sim.advance_to(t_end, |f| {
            if long && f + 1e-12 >= next {
                log.log(
                    Status::Ok,
                    PROGRESS,
                    &format!("step {from:.6e} -> {t_end:.6e} s: {:.0}% done", f * 100.0),
                );
                next += 0.1;
            }
        })
        .map_err(engine_error)?;
        self.outputs = sim.outputs_at(t_end);
        self.time = t_end;
        self.input_derivative = 0.0;
        Ok(())
    }

    fn terminate(&mut self, _log: &dyn Log) -> Result<(), ModelError> {
        Ok(())
    }

    fn reset(&mut self, _log: &dyn Log) -> Result<(), ModelError> {
        *self = MpsCrack::fresh(self.resource_dir.take());
        Ok(())
    }

    fn time(&self) -> f64 {
        self.time
    }

    fn get_real(&self, r: ValueRef, _phase: Phase) -> Result<f64, ModelError> {
        let v = Self::variable(Kind::Real, r)?;
        let o = &self.outputs;
        Ok(match r {
            vr::DRIVE_AMPLITUDE => self.input,
            vr::PROBE_U1 => o.probe[0],
            vr::PROBE_U3 => o.probe[1],
            vr::PROBE2_U1 => o.probe2[0],
            vr::PROBE2_U3 => o.probe2[1],
            vr::CRACK_OPENING => o.opening,
            vr::CRACK_CONTACT_RATIO => o.contact_ratio,
            vr::CRACK_FRICTION_ENERGY => o.friction_energy,
            vr::DRIVE_U3 => o.drive_u3,
            vr::DRIVE_FORCE => o.drive_force,
            vr::DRIVE_VELOCITY => o.drive_v3,
            vr::PROBE_V1 => o.probe_v[0],
            vr::PROBE_V3 => o.probe_v[1],
            vr::PROBE2_V1 => o.probe2_v[0],
            vr::PROBE2_V3 => o.probe2_v[1],
            vr::PROBE_H2 => o.harmonic_db(0, 2),
            vr::PROBE_H3 => o.harmonic_db(0, 3),
            vr::PROBE2_H2 => o.harmonic_db(1, 2),
            vr::PROBE2_H3 => o.harmonic_db(1, 3),
            vr::SOLVER_TIME_STEP => self.with_simulation(|s| s.dt())?,
            vr::SOLVER_STABILITY_LIMIT => self.with_simulation(|s| s.stability_limit())?,
            _ => match self.scene.get(v.name) {
                Some(Value::Real(x)) => x,
                _ => {
                    return Err(ModelError::error(
                        ERR,
                        format!("'{}' is not readable as Real", v.name),
                    ))
                }
            },
        })
    }

    fn get_integer(&self, r: ValueRef, _phase: Phase) -> Result<i32, ModelError> {
        let v = Self::variable(Kind::Integer, r)?;
        if r == vr::MESH_PARTICLES {
            let n = self.with_simulation(|s| s.particles())?;
            // The engine refuses lattices above MAX_PARTICLES (< i32::MAX).
            return i32::try_from(n).map_err(|_| {
                ModelError::error(ERR, format!("'mesh.particles' = {n} exceeds an Integer"))
            });
        }
        match self.scene.get(v.name) {
            Some(Value::Integer(i)) => Ok(i),
            _ => Err(ModelError::error(
                ERR,
                format!("'{}' is not readable as Integer", v.name),
            )),
        }
    }

    fn get_boolean(&self, r: ValueRef, _phase: Phase) -> Result<bool, ModelError> {
        let v = Self::variable(Kind::Boolean, r)?;
        match self.scene.get(v.name) {
            Some(Value::Boolean(b)) => Ok(b),
            _ => Err(ModelError::error(
                ERR,
                format!("'{}' is not readable as Boolean", v.name),
            )),
        }
    }

    fn get_string(&self, r: ValueRef, _phase: Phase) -> Result<String, ModelError> {
        Self::variable(Kind::String, r)?;
        Ok(self.scene_file.clone())
    }

    fn set_real(
        &mut self,
        r: ValueRef,
        value: f64,
        phase: Phase,
        _log: &dyn Log,
    ) -> Result<(), ModelError> {
        let v = Self::variable(Kind::Real, r)?;
        Self::check_settable(v, phase)?;
        Self::check_range(v, value)?;
        if r == vr::DRIVE_AMPLITUDE {
            let l0 = self
                .sim
                .as_ref()
                .map_or(self.scene.mesh.spacing, |s| s.lattice().l0);
            let max = MAX_DRIVE_FRACTION * l0;
            if self.sim.is_some() && value.abs() > max {
                return Err(ModelError::error(
                    ERR,
                    format!(
                        "'drive.amplitude' = {value} m is beyond the small-strain range of the model; allowed range [-{max:e}, {max:e}] m ({MAX_DRIVE_FRACTION} l0)"
                    ),
                ));
            }
            self.input = value;
            return Ok(());
        }
        self.set_value(v, Value::Real(value))
    }

    fn set_integer(
        &mut self,
        r: ValueRef,
        value: i32,
        phase: Phase,
        _log: &dyn Log,
    ) -> Result<(), ModelError> {
        let v = Self::variable(Kind::Integer, r)?;
        Self::check_settable(v, phase)?;
        Self::check_range(v, value as f64)?;
        self.set_value(v, Value::Integer(value))
    }

    fn set_boolean(
        &mut self,
        r: ValueRef,
        value: bool,
        phase: Phase,
        _log: &dyn Log,
    ) -> Result<(), ModelError> {
        let v = Self::variable(Kind::Boolean, r)?;
        Self::check_settable(v, phase)?;
        self.set_value(v, Value::Boolean(value))
    }

    fn set_string(
        &mut self,
        r: ValueRef,
        value: &str,
        phase: Phase,
        _log: &dyn Log,
    ) -> Result<(), ModelError> {
        let v = Self::variable(Kind::String, r)?;
        Self::check_settable(v, phase)?;
        self.scene_file = value.to_string();
        Ok(())
    }

    fn set_real_input_derivative(
        &mut self,
        r: ValueRef,
        order: i32,
        value: f64,
        phase: Phase,
    ) -> Result<(), ModelError> {
        if r != vr::DRIVE_AMPLITUDE {
            return Err(ModelError::error(
                ERR,
                format!("fmi2SetRealInputDerivatives: value reference {r} is not an input (only drive.amplitude, vr {})", vr::DRIVE_AMPLITUDE),
            ));
        }
        if order != 1 {
            return Err(ModelError::error(
                ERR,
                format!("fmi2SetRealInputDerivatives: order {order} for 'drive.amplitude'; only order 1 is supported"),
            ));
        }
        if !value.is_finite() {
            return Err(ModelError::error(
                ERR,
                format!("fmi2SetRealInputDerivatives: the derivative of 'drive.amplitude' = {value}: must be finite"),
            ));
        }
        if phase == Phase::Terminated {
            return Err(ModelError::error(
                ERR,
                "fmi2SetRealInputDerivatives after fmi2Terminate",
            ));
        }
        self.input_derivative = value;
        Ok(())
    }

    fn get_real_output_derivative(&self, r: ValueRef, order: i32) -> Result<f64, ModelError> {
        Err(ModelError::error(
            ERR,
            format!("fmi2GetRealOutputDerivatives (vr {r}, order {order}): output derivatives are not provided (maxOutputDerivativeOrder = 0)"),
        ))
    }

    fn get_state(&self) -> MpsCrackState {
        let sim = self.sim.as_ref().map(|s| s.state());
        MpsCrackState {
            header: self.header(sim.as_ref()),
            sim,
        }
    }

    fn set_state(&mut self, st: &MpsCrackState) -> Result<(), ModelError> {
        // Nothing changes before the state is known to fit: a refusal
        // leaves the instance running.
        self.restore(st).map_err(|e| ModelError {
            unchanged: true,
            ..e
        })
    }

    fn serialized_len(st: &MpsCrackState) -> usize {
        blob::len(st)
    }

    fn check_serializable(st: &MpsCrackState) -> Result<(), ModelError> {
        blob::check_finite(st)
    }

    fn serialize_state(st: &MpsCrackState) -> Vec<u8> {
        blob::to_bytes(st)
    }

    fn deserialize_state(bytes: &[u8]) -> Result<MpsCrackState, ModelError> {
        blob::from_bytes(bytes)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use model_description::{Start, VARIABLES};

    /// What a user of a scene file sees: an empty file, and a further crack
    /// that gives only its centre, take every other value from the
    /// modelDescription's start values (the one table).
    #[test]
    fn scene_file_defaults_are_the_start_values() {
        let want = |start: Start| match start {
            Start::Real(x) => Value::Real(x),
            Start::Integer(i) => Value::Integer(i),
            Start::Boolean(b) => Value::Boolean(b),
            Start::String(_) => unreachable!(),
        };
        let empty = Scene::from_str("", true).expect("an empty scene file");
        let further = Scene::from_str("[[cracks]]\nx1 = 0.01\n", true).expect("a further crack");
        assert_eq!(further.cracks.len(), 1);
        // The further crack in the first crack's place, to read it by name.
        let as_first = Scene {
            crack: further.cracks[0].clone(),
            ..Scene::default()
        };
        let mut checked = 0;
        for v in VARIABLES {
            let Some(start) = v.start else { continue };
            if v.name == "scene.file" {
                continue;
            }
            let got = empty
                .get(v.name)
                .unwrap_or_else(|| panic!("{} is not a scene parameter", v.name));
            assert_eq!(got, want(start), "{} in an empty scene file", v.name);
            if v.name.starts_with("crack.") && v.name != "crack.x1" {
                let got = as_first.get(v.name).expect("a crack parameter");
                assert_eq!(got, want(start), "{} of a further crack", v.name);
                checked += 1;
            }
        }
        assert!(checked > 5, "{checked} crack parameters");
        assert_eq!(as_first.crack.x1, 0.01);
    }

    /// An instance's model part alone is larger than half a kB (the bound
    /// of tests/fmu_memory.rs `instantiate_free_cycles` per cycle rests on
    /// it).
    #[test]
    fn a_model_is_larger_than_half_a_kilobyte() {
        let size = std::mem::size_of::<MpsCrack>();
        assert!(size > 512, "{size} bytes");
    }

    /// Every scene parameter is an FMU variable.
    #[test]
    fn every_scene_parameter_is_in_the_interface() {
        for name in crate::engine::scene::PARAMETER_NAMES {
            assert!(model_description::by_name(name).is_some(), "{name}");
        }
    }
}
