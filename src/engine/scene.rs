//! The scene: every parameter of a run, with units, defaults (the paper's
//! scene, PAPER.md section 5) and validation.
//!
//! Parameter names are the FMU's (`material.C11`, `crack.length`,
//! `mesh.spacing`, ...): the same dotted names address a field in a TOML or
//! JSON scene file (`[material] C11 = 125.5e9`), on the command line
//! (`--set material.C11=125.5e9`) and in the FMU.

use serde::{Deserialize, Serialize};

mod validate;
use std::fmt;
use std::path::Path;

/// The whole description of a run. All quantities in SI units.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Scene {
    pub material: Material,
    pub geometry: Geometry,
    pub crack: Crack,
    /// Further cracks (scene file only; the FMU's parameters set the first,
    /// `crack`). Each is cut, paired and in contact like the first; the
    /// crack outputs cover the faces of all.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub cracks: Vec<Crack>,
    pub drive: Drive,
    /// Observation point A (first probe).
    pub probe: Probe,
    /// Second probe.
    pub probe2: Probe,
    pub mesh: Mesh,
    pub solver: Solver,
    /// The left, right and bottom faces: free (the default) or absorbing
    /// (src/engine/boundary.rs). Left out of a serialized scene while
    /// every face is free with the default layer, so such a scene's text
    /// is what it was before absorbing faces existed.
    #[serde(skip_serializing_if = "Boundary::is_default")]
    pub boundary: Boundary,
}

/// What a face of the rectangle does with the waves reaching it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Face {
    /// Traction-free (the paper's): waves reflect.
    Free,
    /// Traction-free behind a graded damping layer of thickness
    /// `boundary.layer` inside the body: waves are absorbed.
    Absorbing,
}

/// The absorbing layers of the left (x1 = 0), right (x1 = width) and
/// bottom (x3 = 0) faces (the top face carries the drive and stays free).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Boundary {
    pub left: Face,
    pub right: Face,
    pub bottom: Face,
    /// Thickness L of each absorbing face's layer [m], inside the body.
    pub layer: f64,
    /// The layer's damping at the face, sigma_max = strength c / L, with c
    /// the speed of the longitudinal wave along the face's normal [1].
    pub strength: f64,
}

impl Default for Boundary {
    /// Every face free (the start values of the interface's table,
    /// [`Scene::default`]).
    fn default() -> Self {
        Scene::default().boundary
    }
}

impl Boundary {
    /// Whether this is the default (every face free, the table's layer).
    pub fn is_default(&self) -> bool {
        *self == Boundary::default()
    }

    /// Whether any face is absorbing.
    pub fn any(&self) -> bool {
        [self.left, self.right, self.bottom].contains(&Face::Absorbing)
    }
}

/// Orthotropic elastic solid in the (x1, x3) plane (eq. 5).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
#[allow(non_snake_case)]
pub struct Material {
    /// Mass density rho [kg/m^3].
    pub density: f64,
    /// Stiffness C11 [Pa] (fibre direction x1).
    pub C11: f64,
    /// Stiffness C13 = C31 [Pa].
    pub C13: f64,
    /// Stiffness C33 [Pa] (thickness direction x3).
    pub C33: f64,
    /// Shear stiffness C55 [Pa].
    pub C55: f64,
}

impl Default for Material {
    /// Unidirectional CFRP of the paper
    /// (the start values of the interface's table, [`Scene::default`]).
    fn default() -> Self {
        Scene::default().material
    }
}

/// The rectangular body, x1 in [0, width], x3 in [0, height]; the drive is
/// on the top face x3 = height.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Geometry {
    /// Width along x1 [m].
    pub width: f64,
    /// Height along x3 [m].
    pub height: f64,
    /// Periodic along x1 (period = width) instead of free side faces: for
    /// plane-wave verification scenes (scene files only, not an FMU
    /// parameter).
    pub periodic_x1: bool,
    /// Periodic along x3 (period = height): no top and bottom faces.
    pub periodic_x3: bool,
}

impl Default for Geometry {
    /// (the start values of the interface's table, [`Scene::default`]).
    fn default() -> Self {
        Scene::default().geometry
    }
}

/// A straight crack whose faces touch initially (eq. 9).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Crack {
    /// Whether the body has the crack.
    pub enabled: bool,
    /// Centre x1 [m].
    pub x1: f64,
    /// Centre x3 [m].
    pub x3: f64,
    /// Length [m].
    pub length: f64,
    /// Angle of the crack line to the x1 axis [rad], counter-clockwise.
    pub angle: f64,
    /// Dimensionless penalty factor k' of eq. (9), k = k' m / dt^2.
    pub penalty: f64,
    /// Initial opening of the faces [m] (0 = touching, the paper's): a pair
    /// pushes only once it has closed by more than this.
    pub gap: f64,
    /// Static closure pressure on the faces [Pa] (0 = none, the paper's):
    /// the faces are pressed together by residual stress and open only
    /// where the wave's tensile stress across them exceeds it.
    #[serde(rename = "closurePressure")]
    pub closure_pressure: f64,
    /// Standard deviation [m] of a random initial gap added pair by pair
    /// (rough faces; 0 = smooth).
    pub roughness: f64,
    /// Seed of the roughness sample.
    pub seed: u32,
    /// Coulomb friction coefficient of the faces [1] (0 = frictionless,
    /// the paper's).
    pub friction: f64,
}

impl Default for Crack {
    /// (the start values of the interface's table, [`Scene::default`]).
    fn default() -> Self {
        Scene::default().crack
    }
}

/// How the top face is driven.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DriveMode {
    /// The tone burst of eq. (10), generated inside the engine.
    Burst,
    /// The caller supplies the face displacement u3 at each time.
    Direct,
}

/// The transducer on the top face.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Drive {
    pub mode: DriveMode,
    /// Burst amplitude A [m] (u3 = -A sin(2 pi f t), eq. 10).
    pub amplitude: f64,
    /// Burst frequency f [Hz].
    pub frequency: f64,
    /// Burst length in periods [1].
    pub cycles: f64,
    /// Aperture: width of the driven part of the top face [m]; 0 = no drive.
    pub width: f64,
    /// Centre of the aperture along x1 [m].
    pub x1: f64,
}

impl Default for Drive {
    /// (the start values of the interface's table, [`Scene::default`]).
    fn default() -> Self {
        Scene::default().drive
    }
}

/// An observation point [m] and the gate of its harmonic levels [s].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Probe {
    /// x1 [m].
    pub x1: f64,
    /// x3 [m].
    pub x3: f64,
    /// The gate of the running harmonic analysis of u3 (outputs
    /// `probe.h2`, `probe.h3`): the samples of the internal steps at
    /// times since the start in [gate_start, gate_end) [s].
    #[serde(rename = "gateStart")]
    pub gate_start: f64,
    #[serde(rename = "gateEnd")]
    pub gate_end: f64,
}

impl Default for Probe {
    /// Point A: bottom face below the crack centre
    /// (the start values of the interface's table, [`Scene::default`]).
    fn default() -> Self {
        Scene::default().probe
    }
}

/// The particle lattice.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Mesh {
    /// Particle spacing l0 [m]; 0 = chosen from the measured dispersion
    /// for `harmonics` and `accuracy` (`verify::auto_spacing`).
    pub spacing: f64,
    /// Influence radius r_e as a multiple of l0 [1].
    pub radius: f64,
    /// Automatic spacing: the highest harmonic of the drive frequency the
    /// lattice must carry [1].
    pub harmonics: u32,
    /// Automatic spacing: the largest relative phase-speed error allowed
    /// at that harmonic, for every wave type [1].
    pub accuracy: f64,
}

impl Default for Mesh {
    /// (the start values of the interface's table, [`Scene::default`]).
    fn default() -> Self {
        Scene::default().mesh
    }
}

/// Geometric form of the MPS operators.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum GeometricForm {
    /// Weights and directions from the initial lattice: a fixed stencil.
    Linearised,
    /// Weights and directions from the current positions, as written in
    /// eq. (1)-(3).
    Current,
}

/// Which equations of motion.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Formulation {
    /// The paper's eq. (6) (irrotational assumption).
    Paper,
    /// The exact 2D orthotropic equations (src/engine/exact.rs).
    Exact,
    /// The exact equations by high-order summation-by-parts operators
    /// (src/engine/high_order/).
    #[serde(rename = "highorder")]
    HighOrder,
}

impl Formulation {
    /// The number of `solver.formulation`.
    pub fn number(self) -> i32 {
        match self {
            Formulation::Paper => 1,
            Formulation::Exact => 2,
            Formulation::HighOrder => 3,
        }
    }
}

/// Time stepping and execution.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Solver {
    /// Courant number [1]: dt = courant * l0 / c_max, c_max the fastest
    /// longitudinal speed sqrt(max(C11, C33) / rho).
    pub courant: f64,
    pub geometry: GeometricForm,
    pub formulation: Formulation,
    /// Worker threads (0 = all cores).
    pub threads: u32,
    /// Store velocities and displacements below the flush floor
    /// (1.0e-289 in double precision) as +0 in the sweeps
    /// ([`crate::engine::leap`]: the numerical precursor ahead of the wave
    /// decays through the subnormal range, which x86 computes slowly):
    /// faster, and different from IEEE arithmetic only at that scale (at
    /// the probes by at most 9e-280 m on the paper's scene at 0.25 mm,
    /// examples/flush_error.rs). Off by default: the results are then
    /// bit-identical to the reference path.
    #[serde(rename = "flushSubnormals")]
    pub flush_subnormals: bool,
    /// Hold the state (displacements, velocities, accelerations) in single
    /// precision: the sweeps then move twice the particles per vector
    /// instruction and half the bytes. Formulation 1 in the linearised form
    /// only (the fused sweep); positions, coefficients, contact, the drive
    /// and the probes stay in double precision. Its error against double
    /// precision is far below the discretisation error
    /// (docs/accuracy-speed.md, "Single precision"). Subnormal numbers are
    /// then always flushed to zero (`flush_subnormals`). Off by default.
    #[serde(rename = "singlePrecision")]
    pub single_precision: bool,
}

impl Default for Solver {
    /// (the start values of the interface's table, [`Scene::default`]).
    fn default() -> Self {
        Scene::default().solver
    }
}

/// A value of a scene parameter, as the FMU and the command line see it.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    Real(f64),
    Integer(i32),
    Boolean(bool),
}

impl fmt::Display for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Value::Real(x) => write!(f, "{x}"),
            Value::Integer(i) => write!(f, "{i}"),
            Value::Boolean(b) => write!(f, "{b}"),
        }
    }
}

/// One bad field of a scene.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldError {
    /// Dotted parameter name, e.g. `material.C11`.
    pub field: &'static str,
    pub message: String,
}

impl fmt::Display for FieldError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.field, self.message)
    }
}

/// Every bad field of a scene.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneError(pub Vec<FieldError>);

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (n, e) in self.0.iter().enumerate() {
            if n > 0 {
                write!(f, "; ")?;
            }
            write!(f, "{e}")?;
        }
        Ok(())
    }
}

impl std::error::Error for SceneError {}

macro_rules! params {
    ($( $name:literal => $kind:ident $($field:ident).+ ),* $(,)?) => {
        /// Every scene parameter's dotted name.
        pub const PARAMETER_NAMES: &[&str] = &[$($name),*];

        impl Scene {
            /// The value of the parameter `name`.
            pub fn get(&self, name: &str) -> Option<Value> {
                match name {
                    $($name => Some(params!(@get $kind self.$($field).+)),)*
                    _ => None,
                }
            }

            /// Set the parameter `name`; only the type is checked here,
            /// ranges by [`Scene::validate`].
            pub fn set(&mut self, name: &str, value: Value) -> Result<(), FieldError> {
                match name {
                    $($name => params!(@set $kind $name, self.$($field).+, value),)*
                    _ => Err(FieldError {
                        field: "scene",
                        message: format!("unknown parameter '{name}'"),
                    }),
                }
            }
        }
    };
    (@get real $e:expr) => { Value::Real($e) };
    (@get int $e:expr) => { Value::Integer($e as i32) };
    (@get bool $e:expr) => { Value::Boolean($e) };
    (@get mode $e:expr) => { Value::Integer(match $e { DriveMode::Burst => 1, DriveMode::Direct => 2 }) };
    (@get geom $e:expr) => { Value::Integer(match $e { GeometricForm::Linearised => 1, GeometricForm::Current => 2 }) };
    (@get form $e:expr) => { Value::Integer($e.number()) };
    (@get face $e:expr) => { Value::Integer(match $e { Face::Free => 0, Face::Absorbing => 1 }) };
    (@set real $name:literal, $e:expr, $v:expr) => {
        match $v { Value::Real(x) => { $e = x; Ok(()) }, other => Err(type_error($name, "Real", &other)) }
    };
    (@set int $name:literal, $e:expr, $v:expr) => {
        match $v {
            Value::Integer(i) if i >= 0 => { $e = i as u32; Ok(()) },
            Value::Integer(i) => Err(FieldError { field: $name, message: format!("{i} is negative; allowed range is [0, {}]", i32::MAX) }),
            other => Err(type_error($name, "Integer", &other)),
        }
    };
    (@set bool $name:literal, $e:expr, $v:expr) => {
        match $v { Value::Boolean(b) => { $e = b; Ok(()) }, other => Err(type_error($name, "Boolean", &other)) }
    };
    (@set mode $name:literal, $e:expr, $v:expr) => {
        match $v {
            Value::Integer(1) => { $e = DriveMode::Burst; Ok(()) },
            Value::Integer(2) => { $e = DriveMode::Direct; Ok(()) },
            other => Err(FieldError { field: $name, message: format!("{other} is not allowed; 1 = burst, 2 = direct") }),
        }
    };
    (@set geom $name:literal, $e:expr, $v:expr) => {
        match $v {
            Value::Integer(1) => { $e = GeometricForm::Linearised; Ok(()) },
            Value::Integer(2) => { $e = GeometricForm::Current; Ok(()) },
            other => Err(FieldError { field: $name, message: format!("{other} is not allowed; 1 = linearised, 2 = current configuration") }),
        }
    };
    (@set form $name:literal, $e:expr, $v:expr) => {
        match $v {
            Value::Integer(1) => { $e = Formulation::Paper; Ok(()) },
            Value::Integer(2) => { $e = Formulation::Exact; Ok(()) },
            Value::Integer(3) => { $e = Formulation::HighOrder; Ok(()) },
            other => Err(FieldError { field: $name, message: format!("{other} is not allowed; 1 = the paper's eq. (6), 2 = the exact orthotropic equations, 3 = the exact equations of high order") }),
        }
    };
    (@set face $name:literal, $e:expr, $v:expr) => {
        match $v {
            Value::Integer(0) => { $e = Face::Free; Ok(()) },
            Value::Integer(1) => { $e = Face::Absorbing; Ok(()) },
            other => Err(FieldError { field: $name, message: format!("{other} is not allowed; 0 = free, 1 = absorbing") }),
        }
    };
}

fn type_error(field: &'static str, expected: &str, got: &Value) -> FieldError {
    FieldError {
        field,
        message: format!("expected a {expected} value, got {got}"),
    }
}

params! {
    "material.density" => real material.density,
    "material.C11" => real material.C11,
    "material.C13" => real material.C13,
    "material.C33" => real material.C33,
    "material.C55" => real material.C55,
    "geometry.width" => real geometry.width,
    "geometry.height" => real geometry.height,
    "crack.enabled" => bool crack.enabled,
    "crack.x1" => real crack.x1,
    "crack.x3" => real crack.x3,
    "crack.length" => real crack.length,
    "crack.angle" => real crack.angle,
    "crack.penalty" => real crack.penalty,
    "crack.gap" => real crack.gap,
    "crack.closurePressure" => real crack.closure_pressure,
    "crack.roughness" => real crack.roughness,
    "crack.seed" => int crack.seed,
    "crack.friction" => real crack.friction,
    "drive.mode" => mode drive.mode,
    "drive.amplitude" => real drive.amplitude,
    "drive.frequency" => real drive.frequency,
    "drive.cycles" => real drive.cycles,
    "drive.width" => real drive.width,
    "drive.x1" => real drive.x1,
    "probe.x1" => real probe.x1,
    "probe.x3" => real probe.x3,
    "probe2.x1" => real probe2.x1,
    "probe2.x3" => real probe2.x3,
    "probe.gateStart" => real probe.gate_start,
    "probe.gateEnd" => real probe.gate_end,
    "probe2.gateStart" => real probe2.gate_start,
    "probe2.gateEnd" => real probe2.gate_end,
    "mesh.spacing" => real mesh.spacing,
    "mesh.radius" => real mesh.radius,
    "mesh.harmonics" => int mesh.harmonics,
    "mesh.accuracy" => real mesh.accuracy,
    "solver.courant" => real solver.courant,
    "solver.geometry" => geom solver.geometry,
    "solver.formulation" => form solver.formulation,
    "solver.threads" => int solver.threads,
    "solver.flushSubnormals" => bool solver.flush_subnormals,
    "solver.singlePrecision" => bool solver.single_precision,
    "boundary.left" => face boundary.left,
    "boundary.right" => face boundary.right,
    "boundary.bottom" => face boundary.bottom,
    "boundary.layer" => real boundary.layer,
    "boundary.strength" => real boundary.strength,
}

/// Where `x` falls outside parameter `name`'s range in the interface's
/// table (None inside, and for a name the table does not hold).
fn outside(name: &str, x: f64) -> Option<String> {
    model_description::by_name(name).and_then(|v| v.outside(x))
}

/// Fewer particles per wavelength than this at the drive frequency (slowest
/// longitudinal wave) gives a warning.
pub const MIN_PARTICLES_PER_WAVELENGTH: f64 = 8.0;

/// The drive amplitude may reach this fraction of l0: the scheme is a
/// small-strain model.
pub const MAX_DRIVE_FRACTION: f64 = 0.05;

/// More particles than this are refused (memory and time guard).
pub const MAX_PARTICLES: f64 = 2.0e7;

impl Default for Scene {
    /// The paper's scene, with the second probe 10 mm below the crack
    /// centre: every parameter's start value in the interface's table
    /// (modelDescription/src/variables.rs, the one table of names,
    /// defaults and ranges), into a frame of zeros.
    fn default() -> Self {
        let mut s = Scene::blank();
        for &name in PARAMETER_NAMES {
            let start = model_description::by_name(name)
                .and_then(|v| v.start)
                .unwrap_or_else(|| panic!("{name} has no start value in the interface's table"));
            let value = match start {
                model_description::Start::Real(x) => Value::Real(x),
                model_description::Start::Integer(i) => Value::Integer(i),
                model_description::Start::Boolean(b) => Value::Boolean(b),
                model_description::Start::String(_) => panic!("{name}: a string start value"),
            };
            s.set(name, value)
                .unwrap_or_else(|e| panic!("{name}: the table's start value: {e}"));
        }
        s
    }
}

impl Scene {
    /// Every field zero, false or its first variant, no further cracks:
    /// the frame [`Scene::default`] fills with the table's start values.
    fn blank() -> Self {
        let probe = || Probe {
            x1: 0.0,
            x3: 0.0,
            gate_start: 0.0,
            gate_end: 0.0,
        };
        Scene {
            material: Material {
                density: 0.0,
                C11: 0.0,
                C13: 0.0,
                C33: 0.0,
                C55: 0.0,
            },
            geometry: Geometry {
                width: 0.0,
                height: 0.0,
                periodic_x1: false,
                periodic_x3: false,
            },
            crack: Crack {
                enabled: false,
                x1: 0.0,
                x3: 0.0,
                length: 0.0,
                angle: 0.0,
                penalty: 0.0,
                gap: 0.0,
                closure_pressure: 0.0,
                roughness: 0.0,
                seed: 0,
                friction: 0.0,
            },
            cracks: Vec::new(),
            drive: Drive {
                mode: DriveMode::Burst,
                amplitude: 0.0,
                frequency: 0.0,
                cycles: 0.0,
                width: 0.0,
                x1: 0.0,
            },
            probe: probe(),
            probe2: probe(),
            mesh: Mesh {
                spacing: 0.0,
                radius: 0.0,
                harmonics: 0,
                accuracy: 0.0,
            },
            solver: Solver {
                courant: 0.0,
                geometry: GeometricForm::Linearised,
                formulation: Formulation::Paper,
                threads: 0,
                flush_subnormals: false,
                single_precision: false,
            },
            boundary: Boundary {
                left: Face::Free,
                right: Face::Free,
                bottom: Face::Free,
                layer: 0.0,
                strength: 0.0,
            },
        }
    }
}

impl Scene {
    /// The enabled cracks: the first (the FMU's crack.* parameters), then
    /// the scene file's further ones.
    pub fn enabled_cracks(&self) -> Vec<&Crack> {
        std::iter::once(&self.crack)
            .chain(&self.cracks)
            .filter(|c| c.enabled)
            .collect()
    }

    /// The paper's scene (section 5 of PAPER.md) by the paper's method:
    /// the defaults with its eq. (6) (`solver.formulation = 1`) in double
    /// precision. The defaults themselves solve the exact equations
    /// (formulation 3, single precision: the best accuracy per cost,
    /// docs/accuracy-speed.md).
    pub fn paper() -> Self {
        let mut s = Scene::default();
        s.solver.formulation = Formulation::Paper;
        s.solver.single_precision = false;
        s
    }

    /// This scene at Courant 0.3 with the paper's k' = 0.1: the time step
    /// and contact at which the figures of the hard cases, the interface
    /// tests and the examples were measured (the defaults, Courant 0.6 with
    /// k' = 0.4, are the same contact stiffness k at twice the step).
    pub fn at_courant_0_3(mut self) -> Self {
        self.solver.courant = 0.3;
        self.crack.penalty = 0.1;
        self
    }

    /// A 12 mm x 12 mm box of the paper's material at l0 = 0.25 mm (49 x 49
    /// particles): a 4 mm crack 3 mm below the driven 8 mm aperture, probe
    /// A under it on the bottom face, probe 2 at mid-height; the paper's
    /// drive and solver otherwise. The burst claps the crack within a few
    /// hundred steps: the scene of the fast-path, single-precision and
    /// hard-case tests.
    pub fn small_box() -> Self {
        let mut s = Scene::paper();
        s.geometry.width = 0.012;
        s.geometry.height = 0.012;
        s.mesh.spacing = 0.25e-3;
        s.crack.x1 = 0.006;
        s.crack.x3 = 0.009;
        s.crack.length = 0.004;
        s.drive.x1 = 0.006;
        s.drive.width = 0.008;
        s.probe.x1 = 0.006;
        s.probe.x3 = 0.0;
        s.probe2.x1 = 0.006;
        s.probe2.x3 = 0.006;
        s
    }

    /// Read a scene from a TOML (`.toml`) or JSON (any other extension)
    /// file; fields not given keep the defaults (the interface's start
    /// values, [`Scene::default`]).
    pub fn from_file(path: &Path) -> Result<Scene, String> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("cannot read scene file {}: {e}", path.display()))?;
        let is_toml = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("toml"));
        Scene::from_str(&text, is_toml).map_err(|e| format!("{}: {e}", path.display()))
    }

    /// Parse a scene from TOML or JSON text over the paper's defaults.
    pub fn from_str(text: &str, toml_format: bool) -> Result<Scene, String> {
        // Parse into a generic tree and merge it over the defaults (the
        // interface's start values) so an omitted probe2 keeps its default
        // too.
        let base = serde_json::to_value(Scene::default()).map_err(|e| e.to_string())?;
        let over: serde_json::Value = if toml_format {
            let t: toml::Value = toml::from_str(text).map_err(|e| e.to_string())?;
            serde_json::to_value(t).map_err(|e| e.to_string())?
        } else {
            serde_json::from_str(text).map_err(|e| e.to_string())?
        };
        let merged = merge(base, over);
        serde_json::from_value(merged).map_err(|e| e.to_string())
    }

    /// The fastest longitudinal wave speed sqrt(max(C11, C33) / rho) [m/s].
    pub fn c_max(&self) -> f64 {
        (self.material.C11.max(self.material.C33) / self.material.density).sqrt()
    }

    /// The slowest wave speed of the scene's formulation [m/s], for the
    /// resolution check.
    pub fn c_min(&self) -> f64 {
        let m = &self.material;
        match self.solver.formulation {
            Formulation::Paper => {
                // Formulation 1 (eq. 6) carries shear at sqrt(2 C55 / rho).
                let shear = 2.0 * m.C55;
                (m.C11.min(m.C33).min(shear) / m.density).sqrt()
            }
            // The exact equations: the slowest Christoffel speed over the
            // propagation angles (qSV, sqrt(C55 / rho) along the axes).
            Formulation::Exact | Formulation::HighOrder => (0..=90)
                .map(|d| {
                    let a = (d as f64).to_radians();
                    let (c, s) = (a.cos(), a.sin());
                    let g11 = m.C11 * c * c + m.C55 * s * s;
                    let g33 = m.C55 * c * c + m.C33 * s * s;
                    let g13 = (m.C13 + m.C55) * c * s;
                    let low = (g11 + g33) / 2.0 - (((g11 - g33) / 2.0).powi(2) + g13 * g13).sqrt();
                    (low.max(0.0) / m.density).sqrt()
                })
                .fold(f64::INFINITY, f64::min),
        }
    }

    /// The time step dt = courant * l0 / c_max [s].
    pub fn time_step(&self) -> f64 {
        self.solver.courant * self.mesh.spacing / self.c_max()
    }
}

/// Merge `over` into `base` recursively (objects by key, anything else
/// replaced).
fn merge(base: serde_json::Value, over: serde_json::Value) -> serde_json::Value {
    use serde_json::Value as J;
    match (base, over) {
        (J::Object(mut b), J::Object(o)) => {
            for (k, v) in o {
                let merged = match b.remove(&k) {
                    Some(bv) => merge(bv, v),
                    None => v,
                };
                b.insert(k, merged);
            }
            J::Object(b)
        }
        (_, o) => o,
    }
}

#[cfg(test)]
mod tests;
