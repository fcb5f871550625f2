//! The MpsCrack model: the engine behind the FMI 2.0 variables of the
//! model-description crate.
//!
//! Parameters are held in a [`Scene`] (the FMU's parameter names are the
//! scene's); the [`Simulation`] is built at fmi2ExitInitializationMode. A
//! `scene.file` gives a base scene; every parameter the importer sets
//! explicitly overrides the file's value.

use crate::engine::resolve::Resolved;
use crate::engine::scene::{Formulation, Value, MAX_DRIVE_FRACTION};
use crate::engine::solver::{DriveState, Outputs, State as SimState};
use crate::engine::{EngineError, Scene, Simulation};
use fmi_export::{Fmi2Model, InstanceInfo, Log, ModelError, Phase, Status, ValueRef};
use model_description::{by_vr, vr, Causality, Kind, Variability, Variable};
use serde::{Deserialize, Serialize};
use std::cell::RefCell;
use std::path::PathBuf;

const ERR: &str = "logStatusError";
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
#[derive(Clone)]
pub struct MpsCrackState {
    header: Header,
    sim: Option<SimState>,
}

/// The version of the saved-state payload: 1 was the header before it
/// carried its versions, 2 adds them and the resolved spacing, 3 saves the
/// outputs and the drive as the engine's own types (plain serde, no NaN
/// sentinel for "no amplitude in direct drive").
const STATE_SCHEMA: u32 = 3;

/// This engine's version, written into every saved state.
const ENGINE_VERSION: &str = env!("CARGO_PKG_VERSION");

/// The fingerprint of the engine's state layout ([`SimState::LAYOUT`]).
fn layout_fingerprint() -> u64 {
    fmi_export::serial::fnv1a64(SimState::LAYOUT.as_bytes())
}

/// Everything of a saved state but the particle fields (serialized as JSON).
/// Unknown fields are refused: a blob of another layout never restores
/// silently.
#[derive(Clone, Serialize, Deserialize, PartialEq, Debug)]
#[serde(deny_unknown_fields)]
struct Header {
    /// The engine that saved it (crate version), the payload schema and
    /// the state layout's fingerprint: a mismatch is refused, naming both.
    engine: String,
    schema: u32,
    layout: u64,
    scene: Scene,
    explicit: Vec<String>,
    scene_file: String,
    start_time: f64,
    stop_time: Option<f64>,
    time: f64,
    input: f64,
    input_derivative: f64,
    outputs: Outputs,
    sim: Option<SimHeader>,
}

#[derive(Clone, Serialize, Deserialize, PartialEq, Debug)]
#[serde(deny_unknown_fields)]
struct SimHeader {
    /// The spacing the simulation was built with [m] (the resolved one
    /// when mesh.spacing = 0): the lattice size is checked against it.
    spacing: f64,
    step: u64,
    t_start: f64,
    prev: Outputs,
    cur: Outputs,
    drive: DriveState,
    particles: usize,
    /// Friction anchors of the contact pairs [m] (few: in the header).
    slip: Vec<f64>,
    dissipated: f64,
}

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

    fn fresh(resource_dir: Option<PathBuf>) -> Self {
        MpsCrack {
            resource_dir,
            scene: Scene::paper(),
            explicit: Vec::new(),
            scene_file: String::new(),
            sim: None,
            start_time: 0.0,
            stop_time: None,
            time: 0.0,
            input: Scene::paper().drive.amplitude,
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
    fn header(&self, st: Option<&SimState>) -> Header {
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
        // The header is a few kB of JSON; the particle fields (32 bytes a
        // particle, 41 MB at 1.28 M particles) are counted, not written.
        let json = serde_json::to_vec(&st.header).map_or(0, |j| j.len());
        8 + json + st.sim.as_ref().map_or(0, |s| 32 * s.u1.len())
    }

    fn check_serializable(st: &MpsCrackState) -> Result<(), ModelError> {
        let Some(s) = &st.sim else { return Ok(()) };
        let bad = [&s.u1, &s.u3, &s.v1, &s.v3]
            .iter()
            .flat_map(|f| f.iter())
            .chain(&s.slip)
            .any(|x| !x.is_finite());
        if bad || !s.dissipated.is_finite() {
            return Err(ModelError::refused(
                ERR,
                "the FMU state holds non-finite numbers (saved after the simulation blew up); it would not restore",
            ));
        }
        Ok(())
    }

    fn serialize_state(st: &MpsCrackState) -> Vec<u8> {
        let json = serde_json::to_vec(&st.header).expect("the header holds finite numbers only");
        let mut out =
            Vec::with_capacity(8 + json.len() + st.sim.as_ref().map_or(0, |s| 32 * s.u1.len()));
        out.extend_from_slice(&(json.len() as u64).to_le_bytes());
        out.extend_from_slice(&json);
        if let Some(s) = &st.sim {
            for f in [&s.u1, &s.u3, &s.v1, &s.v3] {
                for x in f.iter() {
                    out.extend_from_slice(&x.to_le_bytes());
                }
            }
        }
        out
    }

    fn deserialize_state(bytes: &[u8]) -> Result<MpsCrackState, ModelError> {
        // The layer prefixes the function name.
        let bad = |why: &str| ModelError::error(ERR, why.to_string());
        if bytes.len() < 8 {
            return Err(bad("the model payload is shorter than its length field"));
        }
        let n = u64::from_le_bytes(bytes[..8].try_into().expect("8 bytes")) as usize;
        let rest = &bytes[8..];
        if n > rest.len() {
            return Err(bad("the header length exceeds the payload"));
        }
        let json: serde_json::Value = serde_json::from_slice(&rest[..n])
            .map_err(|e| bad(&format!("the header does not parse: {e}")))?;
        // The versions first, so that a blob of another engine is named as
        // such rather than as a parse error of a field it lacks.
        let engine = json
            .get("engine")
            .and_then(|v| v.as_str())
            .unwrap_or("before 0.1.0's versioned states");
        let schema = json.get("schema").and_then(|v| v.as_u64()).unwrap_or(1);
        let layout = json.get("layout").and_then(|v| v.as_u64());
        if engine != ENGINE_VERSION
            || schema != u64::from(STATE_SCHEMA)
            || layout != Some(layout_fingerprint())
        {
            return Err(bad(&format!(
                "the state was saved by mpscrack {engine} (state schema {schema}, layout {}), this FMU is mpscrack {ENGINE_VERSION} (schema {STATE_SCHEMA}, layout {:016x}); it restores only in the engine that saved it",
                layout.map_or("unknown".to_string(), |l| format!("{l:016x}")),
                layout_fingerprint()
            )));
        }
        let header: Header = serde_json::from_value(json)
            .map_err(|e| bad(&format!("the header does not parse: {e}")))?;
        let fields = &rest[n..];
        let sim = match &header.sim {
            None => {
                if !fields.is_empty() {
                    return Err(bad("particle data without a simulation"));
                }
                None
            }
            Some(sh) => {
                // The lattice the saved scene builds at the saved spacing
                // must hold the saved particles.
                let g = &header.scene.geometry;
                let asked = header.scene.mesh.spacing;
                if !(sh.spacing.is_finite() && sh.spacing > 0.0)
                    || (asked != 0.0 && asked != sh.spacing)
                {
                    return Err(bad(&format!(
                        "the saved spacing {} m does not match the saved scene's mesh.spacing = {asked} m",
                        sh.spacing
                    )));
                }
                // Counted in f64 first: a damaged width must not overflow
                // the lattice's integer size.
                let [nx, nz] = crate::engine::lattice::Lattice::counts(
                    g.width,
                    g.height,
                    sh.spacing,
                    [g.periodic_x1, g.periodic_x3],
                );
                if !(nx >= 1.0 && nz >= 1.0 && nx * nz <= crate::engine::scene::MAX_PARTICLES) {
                    return Err(bad(&format!(
                        "its scene's lattice at l0 = {} m has {nx} x {nz} particles",
                        sh.spacing
                    )));
                }
                // Formulation 3 adds a twin per particle on a crack.
                let (nx, nz) = (nx as usize, nz as usize);
                let count = if header.scene.solver.formulation == Formulation::HighOrder {
                    crate::engine::high_order::particle_count(&header.scene, nx, nz, sh.spacing)
                        .map_err(|e| bad(&e.to_string()))?
                } else {
                    nx * nz
                };
                if count != sh.particles {
                    return Err(bad(&format!(
                        "the state holds {} particles; its scene at l0 = {} m has {count} ({nx} x {nz}{})",
                        sh.particles,
                        sh.spacing,
                        if count != nx * nz { " and the cracks' twins" } else { "" }
                    )));
                }
                let want = sh
                    .particles
                    .checked_mul(32)
                    .ok_or_else(|| bad("particle count overflows"))?;
                if fields.len() != want {
                    return Err(bad(&format!(
                        "expected {want} bytes of particle data for {} particles, found {}",
                        sh.particles,
                        fields.len()
                    )));
                }
                let read = |k: usize| -> Vec<f64> {
                    fields[k * 8 * sh.particles..(k + 1) * 8 * sh.particles]
                        .chunks_exact(8)
                        .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
                        .collect()
                };
                let st = SimState {
                    step: sh.step,
                    t_start: sh.t_start,
                    u1: read(0),
                    u3: read(1),
                    v1: read(2),
                    v3: read(3),
                    prev: sh.prev,
                    cur: sh.cur,
                    drive: sh.drive,
                    slip: sh.slip.clone(),
                    dissipated: sh.dissipated,
                };
                if st
                    .u1
                    .iter()
                    .chain(&st.u3)
                    .chain(&st.v1)
                    .chain(&st.v3)
                    .any(|x| !x.is_finite())
                {
                    return Err(bad("the particle data holds non-finite numbers"));
                }
                Some(st)
            }
        };
        // A state with a simulation must hold the valid scene it was built
        // from. One saved before fmi2ExitInitializationMode holds parameter
        // values the importer may still be changing (each was range-checked
        // by its setter; exitInit checks them together), so it need not be
        // a valid scene yet: fmi2SetFMUstate accepts it, and so does this.
        if header.sim.is_some() {
            header
                .scene
                .validate()
                .map_err(|e| bad(&format!("the saved scene is invalid: {e}")))?;
            // Its cracks make the saved contact pairs (counted once the
            // scene is known to be valid: its mesh.radius bounds the work).
            if let Some(sh) = &header.sim {
                let g = &header.scene.geometry;
                let lattice = crate::engine::lattice::Lattice::with_periodicity(
                    g.width,
                    g.height,
                    sh.spacing,
                    [g.periodic_x1, g.periodic_x3],
                );
                let pairs = crate::engine::crack::pair_count(&header.scene, &lattice)
                    .map_err(|e| bad(&e.to_string()))?;
                if sh.slip.len() != pairs {
                    return Err(bad(&format!(
                        "the state holds {} contact pairs; its scene's cracks at l0 = {} m make {pairs}",
                        sh.slip.len(),
                        sh.spacing
                    )));
                }
            }
        }
        Ok(MpsCrackState { header, sim })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use model_description::{Start, VARIABLES};

    /// The modelDescription's start values are the engine's paper scene.
    #[test]
    fn start_values_are_the_paper_scene() {
        let s = Scene::paper();
        for v in VARIABLES {
            let Some(start) = v.start else { continue };
            if v.name == "scene.file" {
                continue;
            }
            let got = s
                .get(v.name)
                .unwrap_or_else(|| panic!("{} is not a scene parameter", v.name));
            let want = match start {
                Start::Real(x) => Value::Real(x),
                Start::Integer(i) => Value::Integer(i),
                Start::Boolean(b) => Value::Boolean(b),
                Start::String(_) => unreachable!(),
            };
            assert_eq!(got, want, "{}", v.name);
        }
    }

    /// Every field of the saved state is named in SimState::LAYOUT (the
    /// destructuring below fails to compile when a field is added or
    /// removed, so the fingerprint cannot go stale silently).
    #[test]
    fn layout_lists_every_field() {
        let st = SimState {
            step: 0,
            t_start: 0.0,
            u1: vec![],
            u3: vec![],
            v1: vec![],
            v3: vec![],
            prev: Outputs::default(),
            cur: Outputs::default(),
            drive: DriveState::Burst { amplitude: 0.0 },
            slip: vec![],
            dissipated: 0.0,
        };
        let SimState {
            step: _,
            t_start: _,
            u1: _,
            u3: _,
            v1: _,
            v3: _,
            prev: _,
            cur: _,
            drive: _,
            slip: _,
            dissipated: _,
        } = st;
        let Outputs {
            probe: _,
            probe2: _,
            opening: _,
            contact_ratio: _,
            drive_u3: _,
            friction_energy: _,
        } = Outputs::default();
        for name in [
            "step",
            "t_start",
            "u1",
            "u3",
            "v1",
            "v3",
            "prev",
            "cur",
            "drive",
            "slip",
            "dissipated",
            "probe",
            "probe2",
            "opening",
            "contact_ratio",
            "drive_u3",
            "friction_energy",
        ] {
            assert!(SimState::LAYOUT.contains(name), "{name}");
        }
    }

    fn tiny_state(u1: Vec<f64>) -> MpsCrackState {
        let n = u1.len();
        let z = vec![0.0; n];
        let mut header = MpsCrack::fresh(None).header(None);
        header.sim = Some(SimHeader {
            spacing: 1e-3,
            step: 0,
            t_start: 0.0,
            prev: Outputs::default(),
            cur: Outputs::default(),
            drive: DriveState::Burst { amplitude: 1e-8 },
            particles: n,
            slip: vec![],
            dissipated: 0.0,
        });
        MpsCrackState {
            header,
            sim: Some(SimState {
                step: 0,
                t_start: 0.0,
                u1,
                u3: z.clone(),
                v1: z.clone(),
                v3: z,
                prev: Outputs::default(),
                cur: Outputs::default(),
                drive: DriveState::Burst { amplitude: 1e-8 },
                slip: vec![],
                dissipated: 0.0,
            }),
        }
    }

    /// A state holding NaN (saved after a blow-up) is refused when it is
    /// serialized, as an fmi2Error that changes nothing; a finite one is
    /// not. The computed size equals the serialized length.
    #[test]
    fn non_finite_states_are_refused_at_serialization() {
        let ok = tiny_state(vec![0.0, 1e-9, -2e-9]);
        assert!(MpsCrack::check_serializable(&ok).is_ok());
        assert_eq!(
            MpsCrack::serialized_len(&ok),
            MpsCrack::serialize_state(&ok).len()
        );
        let e = MpsCrack::check_serializable(&tiny_state(vec![0.0, f64::NAN, 1.0])).unwrap_err();
        assert!(e.unchanged && e.status == Status::Error, "{e:?}");
        assert!(e.message.contains("non-finite"), "{}", e.message);
        let fresh = MpsCrack::fresh(None).get_state();
        assert!(MpsCrack::check_serializable(&fresh).is_ok());
        assert_eq!(
            MpsCrack::serialized_len(&fresh),
            MpsCrack::serialize_state(&fresh).len()
        );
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
