//! The one definition of every FMU variable and of the units they use.
//!
//! Everything else is derived from [`VARIABLES`]: the `ModelVariables` and
//! `ModelStructure` of modelDescription.xml, the GUID, the documentation and
//! the value-reference dispatch of the FMI layer (through the constants in
//! [`vr`]).
//!
//! Coordinates: x1 runs along the width from the left face, x3 upwards from
//! the bottom face; the drive acts on the top face x3 = `geometry.height`.
//!
//! Value references are unique over all types (FMI 2.0 would allow the same
//! number in different types; one namespace is simpler to dispatch and to
//! read in logs) and grouped by causality: inputs from 1, outputs from 100,
//! parameters from 200 (one decade per component: drive, material, geometry,
//! crack, probes, mesh, solver, scene), calculated parameters from 300.
//! Numbers are stable: a new variable takes a free number, an old one is
//! never renumbered.

/// The FMI 2.0 base type of a variable (the child element of ScalarVariable).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Kind {
    Real,
    Integer,
    Boolean,
    String,
}

impl Kind {
    /// The element name in modelDescription.xml.
    pub const fn as_str(self) -> &'static str {
        match self {
            Kind::Real => "Real",
            Kind::Integer => "Integer",
            Kind::Boolean => "Boolean",
            Kind::String => "String",
        }
    }
}

/// FMI 2.0 causality.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    Local,
    Independent,
}

impl Causality {
    /// The attribute value in modelDescription.xml.
    pub const fn as_str(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::CalculatedParameter => "calculatedParameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
            Causality::Independent => "independent",
        }
    }
}

/// FMI 2.0 variability.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

impl Variability {
    /// The attribute value in modelDescription.xml.
    pub const fn as_str(self) -> &'static str {
        match self {
            Variability::Constant => "constant",
            Variability::Fixed => "fixed",
            Variability::Tunable => "tunable",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        }
    }
}

/// FMI 2.0 `initial` attribute.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Initial {
    Exact,
    Approx,
    Calculated,
}

impl Initial {
    /// The attribute value in modelDescription.xml.
    pub const fn as_str(self) -> &'static str {
        match self {
            Initial::Exact => "exact",
            Initial::Approx => "approx",
            Initial::Calculated => "calculated",
        }
    }
}

/// A start value; its variant matches the variable's [`Kind`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Start {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(&'static str),
}

impl Start {
    /// The kind of value this start value is.
    pub const fn kind(self) -> Kind {
        match self {
            Start::Real(_) => Kind::Real,
            Start::Integer(_) => Kind::Integer,
            Start::Boolean(_) => Kind::Boolean,
            Start::String(_) => Kind::String,
        }
    }
}

/// One FMU variable.
///
/// `min` and `max` apply to Real and Integer variables (for Integer they hold
/// whole numbers); `unit` only to Real variables and must name one of
/// [`UNITS`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Variable {
    /// The structured name, e.g. `crack.length`.
    pub name: &'static str,
    /// The value reference, unique over all variables.
    pub vr: u32,
    pub kind: Kind,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Option<Initial>,
    pub start: Option<Start>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub unit: Option<&'static str>,
    /// One or two sentences: meaning and unit.
    pub description: &'static str,
}

impl Variable {
    /// Where `x` falls outside the variable's range [min, max] (the one
    /// table of ranges: the FMU's setters and the engine's scene check
    /// both read it): the message "x unit is outside the allowed range
    /// [min, max] unit", or None inside (and without a range).
    pub fn outside(&self, x: f64) -> Option<String> {
        let lo = self.min.unwrap_or(f64::NEG_INFINITY);
        let hi = self.max.unwrap_or(f64::INFINITY);
        if x >= lo && x <= hi {
            return None;
        }
        // The dimensionless unit "1" is not printed ("= 10 1" reads badly).
        let unit = self
            .unit
            .filter(|u| *u != "1")
            .map(|u| format!(" {u}"))
            .unwrap_or_default();
        Some(format!(
            "{x}{unit} is outside the allowed range [{lo}, {hi}]{unit}"
        ))
    }
}

/// A unit of the UnitDefinitions element: its exponents of the SI base units
/// (factor 1, offset 0 throughout).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Unit {
    pub name: &'static str,
    pub kg: i32,
    pub m: i32,
    pub s: i32,
    /// Ampere (the electrical units of the Transducer FMU).
    pub a: i32,
    pub rad: i32,
}

const fn unit(name: &'static str, kg: i32, m: i32, s: i32, rad: i32) -> Unit {
    Unit {
        name,
        kg,
        m,
        s,
        a: 0,
        rad,
    }
}

/// A unit with an ampere exponent: kg, m, s, A.
pub(crate) const fn electrical_unit(name: &'static str, kg: i32, m: i32, s: i32, a: i32) -> Unit {
    Unit {
        name,
        kg,
        m,
        s,
        a,
        rad: 0,
    }
}

/// Every unit a variable uses, in the order of UnitDefinitions.
pub const UNITS: &[Unit] = &[
    unit("m", 0, 1, 0, 0),
    unit("s", 0, 0, 1, 0),
    unit("Hz", 0, 0, -1, 0),
    unit("Pa", 1, -1, -2, 0),
    unit("kg/m3", 1, -3, 0, 0),
    unit("rad", 0, 0, 0, 1),
    unit("1", 0, 0, 0, 0),
    unit("J/m", 1, 1, -2, 0),
    unit("m/s", 0, 1, -1, 0),
    unit("dB", 0, 0, 0, 0),
    unit("N/m", 1, 0, -2, 0),
];

/// The value references, by variable name (`drive.amplitude` ->
/// `DRIVE_AMPLITUDE`). [`VARIABLES`] is built from these, so the FMI layer
/// can `match` on them.
pub mod vr {
    // inputs
    pub const DRIVE_AMPLITUDE: u32 = 1;

    // outputs
    pub const PROBE_U1: u32 = 100;
    pub const PROBE_U3: u32 = 101;
    pub const PROBE2_U1: u32 = 102;
    pub const PROBE2_U3: u32 = 103;
    pub const CRACK_OPENING: u32 = 104;
    pub const CRACK_CONTACT_RATIO: u32 = 105;
    pub const DRIVE_U3: u32 = 106;
    pub const CRACK_FRICTION_ENERGY: u32 = 107;
    pub const PROBE_V1: u32 = 108;
    pub const PROBE_V3: u32 = 109;
    pub const PROBE2_V1: u32 = 110;
    pub const PROBE2_V3: u32 = 111;
    pub const PROBE_H2: u32 = 112;
    pub const PROBE_H3: u32 = 113;
    pub const PROBE2_H2: u32 = 114;
    pub const PROBE2_H3: u32 = 115;
    pub const DRIVE_FORCE: u32 = 116;
    pub const DRIVE_VELOCITY: u32 = 117;

    // parameters: drive
    pub const DRIVE_MODE: u32 = 200;
    pub const DRIVE_FREQUENCY: u32 = 201;
    pub const DRIVE_CYCLES: u32 = 202;
    pub const DRIVE_WIDTH: u32 = 203;
    pub const DRIVE_X1: u32 = 204;
    // parameters: material
    pub const MATERIAL_DENSITY: u32 = 210;
    pub const MATERIAL_C11: u32 = 211;
    pub const MATERIAL_C13: u32 = 212;
    pub const MATERIAL_C33: u32 = 213;
    pub const MATERIAL_C55: u32 = 214;
    // parameters: geometry
    pub const GEOMETRY_WIDTH: u32 = 220;
    pub const GEOMETRY_HEIGHT: u32 = 221;
    // parameters: crack
    pub const CRACK_ENABLED: u32 = 230;
    pub const CRACK_X1: u32 = 231;
    pub const CRACK_X3: u32 = 232;
    pub const CRACK_LENGTH: u32 = 233;
    pub const CRACK_ANGLE: u32 = 234;
    pub const CRACK_PENALTY: u32 = 235;
    pub const CRACK_GAP: u32 = 236;
    pub const CRACK_CLOSURE_PRESSURE: u32 = 237;
    pub const CRACK_ROUGHNESS: u32 = 238;
    pub const CRACK_SEED: u32 = 239;
    pub const CRACK_FRICTION: u32 = 280;
    // parameters: probes
    pub const PROBE_X1: u32 = 240;
    pub const PROBE_X3: u32 = 241;
    pub const PROBE2_X1: u32 = 242;
    pub const PROBE2_X3: u32 = 243;
    pub const PROBE_GATE_START: u32 = 244;
    pub const PROBE_GATE_END: u32 = 245;
    pub const PROBE2_GATE_START: u32 = 246;
    pub const PROBE2_GATE_END: u32 = 247;
    // parameters: mesh
    pub const MESH_SPACING: u32 = 250;
    pub const MESH_RADIUS: u32 = 251;
    pub const MESH_HARMONICS: u32 = 252;
    pub const MESH_ACCURACY: u32 = 253;
    // parameters: solver
    pub const SOLVER_GEOMETRY: u32 = 260;
    pub const SOLVER_FORMULATION: u32 = 261;
    pub const SOLVER_THREADS: u32 = 262;
    pub const SOLVER_COURANT: u32 = 263;
    pub const SOLVER_FLUSH_SUBNORMALS: u32 = 264;
    pub const SOLVER_SINGLE_PRECISION: u32 = 265;
    // parameters: scene
    pub const SCENE_FILE: u32 = 270;
    // parameters: boundary
    pub const BOUNDARY_LEFT: u32 = 290;
    pub const BOUNDARY_RIGHT: u32 = 291;
    pub const BOUNDARY_BOTTOM: u32 = 292;
    pub const BOUNDARY_LAYER: u32 = 293;
    pub const BOUNDARY_STRENGTH: u32 = 294;

    // calculated parameters
    pub const SOLVER_TIME_STEP: u32 = 300;
    pub const SOLVER_STABILITY_LIMIT: u32 = 301;
    pub const MESH_PARTICLES: u32 = 302;
}

/// Lengths and positions: metres, from 0 to 10 m.
const LEN_MIN: f64 = 0.0;
const LEN_MAX: f64 = 10.0;
/// Stiffness bound [Pa].
const C_MAX: f64 = 1e13;
/// The end of the gates' range [s]: the default end of probe A's gate,
/// past any run (the whole record).
pub const GATE_MAX: f64 = 1e3;
/// The default end of probe 2's gate [s]: the paper command's gate for the
/// default scene, one drive period before the echo from the bottom face
/// reaches probe 2, (geometry.height + probe2.x3) / sqrt(C33 / rho) -
/// 1 / drive.frequency (`engine::analysis::Gate::before_bottom_echo`; a test
/// of the engine holds the two equal).
pub const PROBE2_GATE_END: f64 = 4.0503211397329134e-5;
/// The default thickness of an absorbing face's layer [m]: 20 particles
/// at the paper's spacing 0.125 mm.
const LAYER_DEFAULT: f64 = 2.5e-3;
const LAYER_DESCRIPTION: &str =
    "Thickness L [m] of the damping layer of each absorbing face, inside the body \
     (used only where a face is absorbing): at least 2 l0, the layers of left and right together \
     thinner than geometry.width, the bottom's thinner than geometry.height. In metres like every \
     length of the scene: what it absorbs depends on its thickness against the wavelength.";
/// The default damping strength of the layers [1].
const STRENGTH_DEFAULT: f64 = 10.0;
const STRENGTH_DESCRIPTION: &str =
    "Damping of the absorbing layers [1]: the velocities of a particle at depth d \
     into a layer are multiplied by exp(-sigma dt) each step, sigma = sigma_max (d / L)^2, \
     sigma_max = boundary.strength c / L with c the longitudinal wave speed along the face's \
     normal (sqrt(C11 / rho) for left and right, sqrt(C33 / rho) for the bottom).";
/// Bound of crack.angle [rad]: just above pi, so that +-pi lie inside and the
/// XML shows a short number.
#[allow(clippy::approx_constant)]
const ANGLE_MAX: f64 = 3.1416;

pub(crate) const fn input_real(
    name: &'static str,
    vr: u32,
    unit: &'static str,
    start: f64,
    description: &'static str,
) -> Variable {
    // FMI 2.0: a continuous input has no `initial` attribute but needs a start.
    Variable {
        name,
        vr,
        kind: Kind::Real,
        causality: Causality::Input,
        variability: Variability::Continuous,
        initial: None,
        start: Some(Start::Real(start)),
        min: None,
        max: None,
        unit: Some(unit),
        description,
    }
}

pub(crate) const fn output_real(
    name: &'static str,
    vr: u32,
    unit: &'static str,
    description: &'static str,
) -> Variable {
    Variable {
        name,
        vr,
        kind: Kind::Real,
        causality: Causality::Output,
        variability: Variability::Continuous,
        initial: Some(Initial::Calculated),
        start: None,
        min: None,
        max: None,
        unit: Some(unit),
        description,
    }
}

pub(crate) const fn param(
    name: &'static str,
    vr: u32,
    kind: Kind,
    start: Start,
    range: Option<(f64, f64)>,
    unit: Option<&'static str>,
    description: &'static str,
) -> Variable {
    let (min, max) = match range {
        Some((lo, hi)) => (Some(lo), Some(hi)),
        None => (None, None),
    };
    Variable {
        name,
        vr,
        kind,
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        initial: Some(Initial::Exact),
        start: Some(start),
        min,
        max,
        unit,
        description,
    }
}

pub(crate) const fn param_real(
    name: &'static str,
    vr: u32,
    unit: &'static str,
    start: f64,
    min: f64,
    max: f64,
    description: &'static str,
) -> Variable {
    param(
        name,
        vr,
        Kind::Real,
        Start::Real(start),
        Some((min, max)),
        Some(unit),
        description,
    )
}

pub(crate) const fn param_int(
    name: &'static str,
    vr: u32,
    start: i32,
    min: i32,
    max: i32,
    description: &'static str,
) -> Variable {
    param(
        name,
        vr,
        Kind::Integer,
        Start::Integer(start),
        Some((min as f64, max as f64)),
        None,
        description,
    )
}

pub(crate) const fn calculated(
    name: &'static str,
    vr: u32,
    kind: Kind,
    unit: Option<&'static str>,
    description: &'static str,
) -> Variable {
    Variable {
        name,
        vr,
        kind,
        causality: Causality::CalculatedParameter,
        variability: Variability::Fixed,
        initial: Some(Initial::Calculated),
        start: None,
        min: None,
        max: None,
        unit,
        description,
    }
}

/// Every FMU variable, in the order of ModelVariables (so entry `i` has the
/// ScalarVariable index `i + 1`). Defaults are the scene of the paper
/// (PAPER.md, section 5).
pub const VARIABLES: &[Variable] = &[
    // ---- input ----
    input_real(
        "drive.amplitude",
        vr::DRIVE_AMPLITUDE,
        "m",
        1e-8,
        "Drive amplitude [m], at most 0.05 mesh.spacing in magnitude (the small-strain range; larger values \
         are refused). Burst mode (drive.mode = 1): the amplitude A \
         of the internal tone burst u3 = -A sin(2 pi f t) on the top face (eq. 10). Direct mode \
         (drive.mode = 2): the top-face displacement u3 itself, interpolated linearly within a \
         step from the input derivative.",
    ),
    // ---- outputs ----
    output_real(
        "probe.u1",
        vr::PROBE_U1,
        "m",
        "Displacement u1 [m] (along x1) at probe point A (probe.x1, probe.x3).",
    ),
    output_real(
        "probe.u3",
        vr::PROBE_U3,
        "m",
        "Displacement u3 [m] (along x3) at probe point A (probe.x1, probe.x3): the transmitted \
         wave of the paper.",
    ),
    output_real(
        "probe2.u1",
        vr::PROBE2_U1,
        "m",
        "Displacement u1 [m] (along x1) at the second probe point (probe2.x1, probe2.x3).",
    ),
    output_real(
        "probe2.u3",
        vr::PROBE2_U3,
        "m",
        "Displacement u3 [m] (along x3) at the second probe point (probe2.x1, probe2.x3).",
    ),
    output_real(
        "crack.opening",
        vr::CRACK_OPENING,
        "m",
        "Mean normal opening [m] of the crack faces relative to their initial gap: positive \
         when open, negative when pressed together; 0 without a crack.",
    ),
    output_real(
        "crack.contactRatio",
        vr::CRACK_CONTACT_RATIO,
        "1",
        "Fraction [1] of the crack-face particle pairs in penalty contact (eq. 9), from 0 to 1; \
         0 without a crack.",
    ),
    output_real(
        "drive.u3",
        vr::DRIVE_U3,
        "m",
        "Top-face displacement u3 [m] applied by the drive in this step, at the current \
         communication point.",
    ),
    output_real(
        "crack.frictionEnergy",
        vr::CRACK_FRICTION_ENERGY,
        "J/m",
        "Energy [J/m] (per unit thickness) dissipated by friction on the crack faces since \
         the start; 0 without friction (crack.friction = 0).",
    ),
    output_real(
        "probe.v1",
        vr::PROBE_V1,
        "m/s",
        "Velocity v1 [m/s] (along x1) at probe point A: the bilinear read of the particle \
         velocities, as probe.u1 of the displacements. Interpolated to the communication point \
         like probe.u1; each internal step's velocity is that of the step, (u_k - u_{k-1}) / dt \
         (symplectic Euler), so the output is the velocity half an internal step \
         (solver.timeStep / 2) before the communication point.",
    ),
    output_real(
        "probe.v3",
        vr::PROBE_V3,
        "m/s",
        "Velocity v3 [m/s] (along x3) at probe point A, read and interpolated as probe.v1: \
         the velocity half an internal step before the communication point.",
    ),
    output_real(
        "probe2.v1",
        vr::PROBE2_V1,
        "m/s",
        "Velocity v1 [m/s] (along x1) at the second probe point, read and interpolated as \
         probe.v1: the velocity half an internal step before the communication point.",
    ),
    output_real(
        "probe2.v3",
        vr::PROBE2_V3,
        "m/s",
        "Velocity v3 [m/s] (along x3) at the second probe point, read and interpolated as \
         probe.v1: the velocity half an internal step before the communication point.",
    ),
    output_real(
        "probe.h2",
        vr::PROBE_H2,
        "dB",
        "Level [dB] of u3 at probe point A at twice drive.frequency relative to the level at \
         drive.frequency, 20 log10 (X(2 f0) / X(f0)), X the magnitudes of the exact-bin Fourier \
         sums of the u3 samples of every internal step in the gate [probe.gateStart, probe.gateEnd) up to \
         the communication point, as engine::analysis computes them from that record; \
         updated every internal step. -300 dB (the floor) while the gate holds no sample with \
         content at drive.frequency; clamped to [-300, 300] dB. Ahead of the wave the levels \
         are those of the round-off-level precursor: read them once the wave has passed.",
    ),
    output_real(
        "probe.h3",
        vr::PROBE_H3,
        "dB",
        "Level [dB] of u3 at probe point A at three times drive.frequency relative to the \
         level at drive.frequency, as probe.h2.",
    ),
    output_real(
        "probe2.h2",
        vr::PROBE2_H2,
        "dB",
        "Level [dB] of u3 at the second probe point at twice drive.frequency relative to the \
         level at drive.frequency, as probe.h2 over the gate [probe2.gateStart, \
         probe2.gateEnd).",
    ),
    output_real(
        "probe2.h3",
        vr::PROBE2_H3,
        "dB",
        "Level [dB] of u3 at the second probe point at three times drive.frequency relative to \
         the level at drive.frequency, as probe2.h2.",
    ),
    output_real(
        "drive.force",
        vr::DRIVE_FORCE,
        "N/m",
        "Reaction [N/m] (per unit thickness) of the plate on the driven face: the sum over the \
         driven top-face particles of mass times the acceleration the rest of the plate gives \
         them (eq. 6, before the drive's constraint overrides their motion); positive when \
         the plate pushes the face outwards (+x3), so pressing the face in (u3 < 0) gives a \
         positive force. Each internal step's value is the reaction at the start of the \
         step; interpolated to the communication point like drive.u3, the output is the \
         reaction one internal step (solver.timeStep) before it, 0 before the first step. \
         The work the face does on the plate in an internal step is -(F + F') / 2 v dt, F \
         this step's reaction, F' the next step's and v its drive.velocity (the scheme's \
         energy balance, exact). \
         In either drive mode (after the burst the held face's reaction).",
    ),
    output_real(
        "drive.velocity",
        vr::DRIVE_VELOCITY,
        "m/s",
        "Velocity v3 [m/s] (along x3) the drive gave the driven face in the internal step, \
         (u_k - u_{k-1}) / dt, interpolated like probe.v3: the face velocity half an internal \
         step before the communication point.",
    ),
    // ---- parameters: drive ----
    param_int(
        "drive.mode",
        vr::DRIVE_MODE,
        1,
        1,
        2,
        "Drive mode: 1 = burst, the internal tone burst of eq. (10) with amplitude \
         drive.amplitude; 2 = direct, the input drive.amplitude is the top-face displacement.",
    ),
    param_real(
        "drive.frequency",
        vr::DRIVE_FREQUENCY,
        "Hz",
        1e6,
        1e3,
        1e8,
        "Frequency f [Hz] of the tone burst (burst mode); the paper uses 1 MHz.",
    ),
    param_real(
        "drive.cycles",
        vr::DRIVE_CYCLES,
        "1",
        5.0,
        0.5,
        100.0,
        "Length of the tone burst in cycles [1] (burst mode); the paper uses 5.",
    ),
    param_real(
        "drive.width",
        vr::DRIVE_WIDTH,
        "m",
        0.05,
        LEN_MIN,
        LEN_MAX,
        "Width [m] of the transducer aperture on the top face, centred at drive.x1, over which \
         the drive displacement is applied.",
    ),
    param_real(
        "drive.x1",
        vr::DRIVE_X1,
        "m",
        0.025,
        LEN_MIN,
        LEN_MAX,
        "Position x1 [m] of the centre of the transducer aperture, from the left face.",
    ),
    // ---- parameters: material ----
    param_real(
        "material.density",
        vr::MATERIAL_DENSITY,
        "kg/m3",
        1600.0,
        1.0,
        1e5,
        "Mass density rho [kg/m3] (eq. 4); unidirectional CFRP: 1600.",
    ),
    param_real(
        "material.C11",
        vr::MATERIAL_C11,
        "Pa",
        125.5e9,
        0.0,
        C_MAX,
        "Stiffness C11 [Pa] along the fibres, x1 (eq. 5-6).",
    ),
    param_real(
        "material.C13",
        vr::MATERIAL_C13,
        "Pa",
        8.0e9,
        -C_MAX,
        C_MAX,
        "Coupling stiffness C13 = C31 [Pa] (eq. 5-6); may be negative.",
    ),
    param_real(
        "material.C33",
        vr::MATERIAL_C33,
        "Pa",
        15.1e9,
        0.0,
        C_MAX,
        "Stiffness C33 [Pa] across the fibres, x3 (eq. 5-6).",
    ),
    param_real(
        "material.C55",
        vr::MATERIAL_C55,
        "Pa",
        6.5e9,
        0.0,
        C_MAX,
        "Shear stiffness C55 [Pa] in the x1-x3 plane (eq. 5-6).",
    ),
    // ---- parameters: geometry ----
    param_real(
        "geometry.width",
        vr::GEOMETRY_WIDTH,
        "m",
        0.05,
        LEN_MIN,
        LEN_MAX,
        "Width [m] of the rectangular domain along x1.",
    ),
    param_real(
        "geometry.height",
        vr::GEOMETRY_HEIGHT,
        "m",
        0.1,
        LEN_MIN,
        LEN_MAX,
        "Height [m] of the rectangular domain along x3; the drive acts on the top face \
         x3 = geometry.height.",
    ),
    // ---- parameters: crack ----
    param(
        "crack.enabled",
        vr::CRACK_ENABLED,
        Kind::Boolean,
        Start::Boolean(true),
        None,
        None,
        "Whether the crack is present; false gives the intact reference solid.",
    ),
    param_real(
        "crack.x1",
        vr::CRACK_X1,
        "m",
        0.025,
        LEN_MIN,
        LEN_MAX,
        "Position x1 [m] of the crack centre, from the left face.",
    ),
    param_real(
        "crack.x3",
        vr::CRACK_X3,
        "m",
        0.0375,
        LEN_MIN,
        LEN_MAX,
        "Position x3 [m] of the crack centre, above the bottom face.",
    ),
    param_real(
        "crack.length",
        vr::CRACK_LENGTH,
        "m",
        0.002,
        LEN_MIN,
        LEN_MAX,
        "Length [m] of the crack.",
    ),
    param_real(
        "crack.angle",
        vr::CRACK_ANGLE,
        "rad",
        0.0,
        -ANGLE_MAX,
        ANGLE_MAX,
        "Angle [rad] of the crack to the x1 axis; 0 = horizontal, normal to the incident wave.",
    ),
    param_real(
        "crack.penalty",
        vr::CRACK_PENALTY,
        "1",
        0.4,
        0.0,
        2.0,
        "Penalty factor k' [1] of the contact stiffness k = k' m / dt^2 between the crack \
         faces (eq. 9). The paper uses 0.1 at a time step it does not give; the default 0.4 \
         at solver.courant = 0.6 is the stiffness of 0.1 at Courant 0.3. When changing \
         solver.courant, scale this by (C_new / C_old)^2 to keep the contact the same. A face pair is a spring of frequency \
         sqrt(2 k') / dt, unstable under symplectic Euler from k' = 2 on (slightly less with \
         the elastic stiffness: refused at initialization with the bound).",
    ),
    param_real(
        "crack.gap",
        vr::CRACK_GAP,
        "m",
        0.0,
        0.0,
        1e-3,
        "Initial opening [m] of the crack faces (0 = touching, the paper's): a face pair \
         pushes only once it has closed by more than this; at most l0 (refused above). In a \
         plane wave the faces close when the incident displacement reaches gap / 2.",
    ),
    param_real(
        "crack.closurePressure",
        vr::CRACK_CLOSURE_PRESSURE,
        "Pa",
        0.0,
        0.0,
        1e9,
        "Static pressure [Pa] pressing the crack faces together (residual stress; 0 = none, \
         the paper's): the faces act as bonded until the wave's tensile stress across them \
         exceeds it. Excludes crack.gap > 0.",
    ),
    param_real(
        "crack.roughness",
        vr::CRACK_ROUGHNESS,
        "m",
        0.0,
        0.0,
        1e-3,
        "Standard deviation [m] of a random initial gap added pair by pair (rough faces, \
         seeded by crack.seed; 0 = smooth); at most l0.",
    ),
    param_int(
        "crack.seed",
        vr::CRACK_SEED,
        0,
        0,
        i32::MAX,
        "Seed of the crack.roughness sample (the same seed gives the same faces).",
    ),
    // ---- parameters: probes ----
    param_real(
        "probe.x1",
        vr::PROBE_X1,
        "m",
        0.025,
        LEN_MIN,
        LEN_MAX,
        "Position x1 [m] of probe point A, from the left face.",
    ),
    param_real(
        "probe.x3",
        vr::PROBE_X3,
        "m",
        0.0,
        LEN_MIN,
        LEN_MAX,
        "Position x3 [m] of probe point A above the bottom face; 0 = on the bottom face, \
         below the crack.",
    ),
    param_real(
        "probe2.x1",
        vr::PROBE2_X1,
        "m",
        0.025,
        LEN_MIN,
        LEN_MAX,
        "Position x1 [m] of the second probe point, from the left face.",
    ),
    param_real(
        "probe2.x3",
        vr::PROBE2_X3,
        "m",
        0.0275,
        LEN_MIN,
        LEN_MAX,
        "Position x3 [m] of the second probe point above the bottom face; by default 10 mm \
         below the crack centre.",
    ),
    param_real(
        "probe.gateStart",
        vr::PROBE_GATE_START,
        "s",
        0.0,
        0.0,
        GATE_MAX,
        "Start [s] of the gate of probe.h2 and probe.h3, in time since the start of the run \
         (startTime, where the burst starts): the u3 samples of the internal steps at probe \
         point A at times t from the start with probe.gateStart <= t < probe.gateEnd.",
    ),
    param_real(
        "probe.gateEnd",
        vr::PROBE_GATE_END,
        "s",
        GATE_MAX,
        0.0,
        GATE_MAX,
        "End [s] of the gate of probe.h2 and probe.h3 (see probe.gateStart), after \
         probe.gateStart. The default 1000 s takes the whole run, as the paper command reads \
         probe A (not gated: on the bottom face its echo arrives with the direct wave).",
    ),
    param_real(
        "probe2.gateStart",
        vr::PROBE2_GATE_START,
        "s",
        0.0,
        0.0,
        GATE_MAX,
        "Start [s] of the gate of probe2.h2 and probe2.h3, in time since the start of the \
         run, as probe.gateStart for the second probe point.",
    ),
    param_real(
        "probe2.gateEnd",
        vr::PROBE2_GATE_END,
        "s",
        PROBE2_GATE_END,
        0.0,
        GATE_MAX,
        "End [s] of the gate of probe2.h2 and probe2.h3, after probe2.gateStart. The default \
         is the paper command's gate for the default scene: one drive period before the echo \
         from the bottom face reaches the second probe, (geometry.height + probe2.x3) / \
         sqrt(C33 / rho) - 1 / drive.frequency = 40.503 us; it is not recomputed when the \
         scene changes.",
    ),
    // ---- parameters: mesh ----
    param_real(
        "mesh.spacing",
        vr::MESH_SPACING,
        "m",
        0.125e-3,
        0.0,
        0.01,
        "Initial particle spacing l0 [m] of the square lattice; 0 = automatic: the largest l0 \
         at which every plane wave (P along x1 and x3, S) at mesh.harmonics times \
         drive.frequency has a measured phase-speed error of at most mesh.accuracy (logged at \
         initialization).",
    ),
    param_real(
        "mesh.radius",
        vr::MESH_RADIUS,
        "1",
        2.1,
        1.01,
        4.0,
        "Influence radius r_e of the MPS operators (eq. 1-3) as a multiple of l0 [1]; above 1 \
         so the nearest neighbours interact. 2.1 gives the 12 neighbours of the fast stencil.",
    ),
    param_int(
        "mesh.harmonics",
        vr::MESH_HARMONICS,
        3,
        1,
        10,
        "Automatic spacing (mesh.spacing = 0): the highest harmonic of drive.frequency the \
         lattice must carry.",
    ),
    param_real(
        "mesh.accuracy",
        vr::MESH_ACCURACY,
        "1",
        0.01,
        1e-3,
        0.2,
        "Automatic spacing (mesh.spacing = 0): the largest relative phase-speed error [1] \
         allowed at that harmonic for every wave type (0.01: about 0.0645 mm for the paper's \
         scene and 3 harmonics).",
    ),
    // ---- parameters: solver ----
    param_int(
        "solver.geometry",
        vr::SOLVER_GEOMETRY,
        1,
        1,
        2,
        "Kinematics: 1 = linearised, MPS weights precomputed on the initial lattice; \
         2 = current configuration: with solver.formulation = 1 eq. (1)-(3) evaluated on \
         the deformed positions (not energy conserving at large drive), with \
         solver.formulation = 2 the Green-Lagrange strain energy (geometrically nonlinear, \
         energy conserving; about 2.5 times the run time of its linearised form).",
    ),
    param_int(
        "solver.formulation",
        vr::SOLVER_FORMULATION,
        3,
        1,
        3,
        "Equations of motion: 1 = the paper's eq. (6) (its shear waves run at \
         sqrt(2 C55 / rho)); 2 = the exact orthotropic equations (shear at sqrt(C55 / rho)) \
         by second-order MPS operators; 3 (the default) = the exact equations by energy-stable \
         summation-by-parts operators of order six on the lattice (phase error 2e-5 at 10 \
         particles per wavelength; horizontal cracks only, on the nearest particle row; \
         solver.geometry = 1 only). At the default spacing 3 is within 1 dB of the converged \
         exact physics on the paper's probe 2 levels, 1 is not (docs/accuracy-speed.md, \
         \"Choosing the defaults\"); 1 reproduces the paper (`fmu paper` uses it).",
    ),
    param_int(
        "solver.threads",
        vr::SOLVER_THREADS,
        0,
        0,
        256,
        "Number of worker threads; 0 = one per available core.",
    ),
    param_real(
        "solver.courant",
        vr::SOLVER_COURANT,
        "1",
        0.6,
        1e-3,
        2.0,
        "Courant number [1]: the internal time step is dt = solver.courant * l0 / c_max, \
         c_max the fastest wave speed of the material. The limit is measured for each scene \
         at initialization (1.95 for the paper's material with formulation 1, 1.12 with \
         formulation 2) and a step above it is refused. The default 0.6 keeps the paper's \
         harmonic levels within 0.2 dB of C = 0.1 at the same contact stiffness \
         (docs/accuracy-speed.md).",
    ),
    param(
        "solver.flushSubnormals",
        vr::SOLVER_FLUSH_SUBNORMALS,
        Kind::Boolean,
        Start::Boolean(false),
        None,
        None,
        "Store velocities and displacements smaller in magnitude than 1.0e-289 (m/s, m) as +0 \
         in the sweeps (every solver.formulation), by a compare and select in the kernels' \
         arithmetic: the numerical precursor ahead of the wave decays through the subnormal range \
         (below 2.2e-308), which the processor computes slowly, and rows flushed to +0 count as \
         at rest. On the paper's run at 0.125 mm, double precision, 2 threads: 5 to 20 % faster \
         (docs/performance.md, \"The flush in the kernels\"); the outputs then differ from IEEE \
         arithmetic by at most about 1e-279 m (examples/flush_error.rs). Off: bit-identical to \
         the reference implementation. Always on with solver.singlePrecision (floor 8.1e-28).",
    ),
    param(
        "solver.singlePrecision",
        vr::SOLVER_SINGLE_PRECISION,
        Kind::Boolean,
        Start::Boolean(true),
        None,
        None,
        "Hold the state (displacements, velocities, accelerations) in single precision, \
         values below 8.1e-28 flushed to +0 (solver.flushSubnormals): about 2.4 times the particle updates per second \
         with solver.formulation = 1 (the paper's scene at 0.125 mm on 2 cores: 664 against 278 million per second, \
         docs/performance.md), about 1.4 times with solver.formulation = 3. Positions, coefficients, contact, drive and probes stay in \
         double precision. The precision's effect on the harmonic levels and the probe 2 waveform \
         stays far below the discretisation error on every rung of the paper's scene \
         (docs/accuracy-speed.md, \"Single precision\", per formulation). \
         Applies to the formulations with a single-precision sweep: 1 (solver.geometry = 1, not periodic along x3) and 3; \
         with the others the state stays in double precision and the log says so.",
    ),
    // ---- parameters: scene ----
    param(
        "scene.file",
        vr::SCENE_FILE,
        Kind::String,
        Start::String(""),
        None,
        None,
        "Path of a TOML or JSON scene file, relative to the FMU resources directory or \
         absolute; empty = none.",
    ),
    param_real(
        "crack.friction",
        vr::CRACK_FRICTION,
        "1",
        0.0,
        0.0,
        10.0,
        "Coulomb friction coefficient mu [1] of the crack faces (0 = frictionless, the \
         paper's): pairs in contact carry a tangential penalty spring of the normal stiffness \
         up to mu times their normal force (closure pressure included), then slip; the \
         dissipated energy is the output crack.frictionEnergy.",
    ),
    // ---- parameters: boundary ----
    param_int(
        "boundary.left",
        vr::BOUNDARY_LEFT,
        0,
        0,
        1,
        "The left face x1 = 0: 0 = free (traction-free, waves reflect; the paper's), \
         1 = absorbing (traction-free behind a graded damping layer of thickness boundary.layer \
         inside the body, docs/method.md, \"Absorbing faces\").",
    ),
    param_int(
        "boundary.right",
        vr::BOUNDARY_RIGHT,
        0,
        0,
        1,
        "The right face x1 = geometry.width: 0 = free, 1 = absorbing (as boundary.left).",
    ),
    param_int(
        "boundary.bottom",
        vr::BOUNDARY_BOTTOM,
        0,
        0,
        1,
        "The bottom face x3 = 0: 0 = free, 1 = absorbing (as boundary.left). The top face \
         carries the drive and is always free.",
    ),
    param_real(
        "boundary.layer",
        vr::BOUNDARY_LAYER,
        "m",
        LAYER_DEFAULT,
        0.0,
        LEN_MAX,
        LAYER_DESCRIPTION,
    ),
    param_real(
        "boundary.strength",
        vr::BOUNDARY_STRENGTH,
        "1",
        STRENGTH_DEFAULT,
        0.0,
        100.0,
        STRENGTH_DESCRIPTION,
    ),
    // ---- calculated parameters ----
    calculated(
        "solver.timeStep",
        vr::SOLVER_TIME_STEP,
        Kind::Real,
        Some("s"),
        "Internal time step dt [s] of the symplectic Euler scheme (eq. 7-8), from \
         solver.courant.",
    ),
    calculated(
        "solver.stabilityLimit",
        vr::SOLVER_STABILITY_LIMIT,
        Kind::Real,
        Some("s"),
        "Largest stable time step [s] measured for this scene at initialization.",
    ),
    calculated(
        "mesh.particles",
        vr::MESH_PARTICLES,
        Kind::Integer,
        None,
        "Number of particles in the scene.",
    ),
];

/// The variable of this name.
pub fn by_name(name: &str) -> Option<&'static Variable> {
    VARIABLES.iter().find(|v| v.name == name)
}

/// The variable of this type and value reference.
pub fn by_vr(kind: Kind, vr: u32) -> Option<&'static Variable> {
    VARIABLES.iter().find(|v| v.kind == kind && v.vr == vr)
}

/// The 1-based ScalarVariable index of the variable of this name.
pub fn index_of(name: &str) -> Option<usize> {
    VARIABLES.iter().position(|v| v.name == name).map(|i| i + 1)
}

/// The unit definition of this name.
pub fn unit_by_name(name: &str) -> Option<&'static Unit> {
    UNITS.iter().find(|u| u.name == name)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashSet;

    #[test]
    fn names_and_value_references_are_unique() {
        let mut names = HashSet::new();
        let mut vrs = HashSet::new();
        for v in VARIABLES {
            assert!(names.insert(v.name), "duplicate name {}", v.name);
            assert!(
                vrs.insert(v.vr),
                "duplicate value reference {} ({})",
                v.vr,
                v.name
            );
        }
    }

    #[test]
    fn names_follow_the_structured_convention() {
        for v in VARIABLES {
            for part in v.name.split('.') {
                let mut chars = part.chars();
                let first = chars
                    .next()
                    .unwrap_or_else(|| panic!("empty part in {}", v.name));
                assert!(first.is_ascii_alphabetic(), "{}", v.name);
                assert!(chars.all(|c| c.is_ascii_alphanumeric()), "{}", v.name);
            }
        }
    }

    #[test]
    fn value_references_are_grouped_by_causality() {
        for v in VARIABLES {
            let range = match v.causality {
                Causality::Input => 1..100,
                Causality::Output => 100..200,
                Causality::Parameter => 200..300,
                Causality::CalculatedParameter => 300..400,
                other => panic!("{}: unexpected causality {other:?}", v.name),
            };
            assert!(
                range.contains(&v.vr),
                "{}: vr {} outside {range:?}",
                v.name,
                v.vr
            );
        }
    }

    #[test]
    fn table_is_in_value_reference_order() {
        // Not required by FMI, but it keeps indices and value references in
        // the same order, which makes the XML easy to read.
        for pair in VARIABLES.windows(2) {
            assert!(
                pair[0].vr < pair[1].vr,
                "{} before {}",
                pair[0].name,
                pair[1].name
            );
        }
    }

    #[test]
    fn start_values_match_kind() {
        for v in VARIABLES {
            if let Some(s) = v.start {
                assert_eq!(s.kind(), v.kind, "{}", v.name);
            }
        }
    }

    #[test]
    fn causality_variability_initial_combinations_are_valid_fmi2() {
        for v in VARIABLES {
            match v.causality {
                Causality::Input => {
                    assert!(v.initial.is_none(), "{}: input with initial", v.name);
                    assert!(v.start.is_some(), "{}: input needs a start value", v.name);
                }
                Causality::Output => {
                    assert_eq!(v.initial, Some(Initial::Calculated), "{}", v.name);
                    assert!(
                        v.start.is_none(),
                        "{}: calculated output with start",
                        v.name
                    );
                }
                Causality::Parameter => {
                    assert!(
                        matches!(v.variability, Variability::Fixed | Variability::Tunable),
                        "{}",
                        v.name
                    );
                    assert_eq!(v.initial, Some(Initial::Exact), "{}", v.name);
                    assert!(
                        v.start.is_some(),
                        "{}: parameter needs a start value",
                        v.name
                    );
                }
                Causality::CalculatedParameter => {
                    assert!(
                        matches!(v.variability, Variability::Fixed | Variability::Tunable),
                        "{}",
                        v.name
                    );
                    assert_eq!(v.initial, Some(Initial::Calculated), "{}", v.name);
                    assert!(v.start.is_none(), "{}", v.name);
                }
                other => panic!("{}: unexpected causality {other:?}", v.name),
            }
            if v.variability == Variability::Continuous {
                assert_eq!(
                    v.kind,
                    Kind::Real,
                    "{}: only Real may be continuous",
                    v.name
                );
            }
        }
    }

    #[test]
    fn starts_lie_within_min_max() {
        for v in VARIABLES {
            let start = match v.start {
                Some(Start::Real(x)) => x,
                Some(Start::Integer(i)) => f64::from(i),
                _ => continue,
            };
            assert!(start.is_finite(), "{}: start {start} not finite", v.name);
            if let Some(min) = v.min {
                assert!(start >= min, "{}: start {start} < min {min}", v.name);
            }
            if let Some(max) = v.max {
                assert!(start <= max, "{}: start {start} > max {max}", v.name);
            }
            if let (Some(min), Some(max)) = (v.min, v.max) {
                assert!(min <= max, "{}", v.name);
            }
        }
        // Every Real parameter has a range.
        for v in VARIABLES
            .iter()
            .filter(|v| v.causality == Causality::Parameter && v.kind == Kind::Real)
        {
            assert!(v.min.is_some() && v.max.is_some(), "{}: no range", v.name);
        }
    }

    #[test]
    fn ranges_units_only_where_fmi2_allows_them() {
        for v in VARIABLES {
            match v.kind {
                Kind::Real => assert!(v.unit.is_some(), "{}: Real without unit", v.name),
                Kind::Integer => {
                    assert!(v.unit.is_none(), "{}: Integer has no unit in FMI 2", v.name);
                    for b in [v.min, v.max].into_iter().flatten() {
                        assert!(
                            b.fract() == 0.0
                                && b >= f64::from(i32::MIN)
                                && b <= f64::from(i32::MAX),
                            "{}: Integer bound {b} is not an i32",
                            v.name
                        );
                    }
                }
                Kind::Boolean | Kind::String => {
                    assert!(
                        v.unit.is_none() && v.min.is_none() && v.max.is_none(),
                        "{}",
                        v.name
                    );
                }
            }
        }
    }

    #[test]
    fn units_are_defined_and_used() {
        for v in VARIABLES {
            if let Some(u) = v.unit {
                assert!(
                    unit_by_name(u).is_some(),
                    "{}: unit {u} not in UNITS",
                    v.name
                );
            }
        }
        for u in UNITS {
            assert!(
                VARIABLES.iter().any(|v| v.unit == Some(u.name)),
                "unit {} is not used",
                u.name
            );
        }
        let names: HashSet<_> = UNITS.iter().map(|u| u.name).collect();
        assert_eq!(names.len(), UNITS.len(), "duplicate unit");
        let pa = unit_by_name("Pa").unwrap();
        assert_eq!((pa.kg, pa.m, pa.s), (1, -1, -2));
    }

    #[test]
    fn descriptions_are_sentences_with_units() {
        for v in VARIABLES {
            assert!(v.description.ends_with('.'), "{}", v.name);
            assert!(!v.description.contains("  "), "{}: double space", v.name);
            if let Some(u) = v.unit {
                assert!(
                    v.description.contains(&format!("[{u}]")),
                    "{}: description does not state [{u}]",
                    v.name
                );
            }
        }
    }

    #[test]
    fn lookups() {
        let a = by_name("drive.amplitude").unwrap();
        assert_eq!(a.vr, vr::DRIVE_AMPLITUDE);
        assert_eq!(by_vr(Kind::Real, vr::DRIVE_AMPLITUDE), Some(a));
        assert_eq!(by_vr(Kind::Integer, vr::DRIVE_AMPLITUDE), None);
        assert_eq!(
            by_vr(Kind::Boolean, vr::CRACK_ENABLED).unwrap().name,
            "crack.enabled"
        );
        assert_eq!(
            by_vr(Kind::String, vr::SCENE_FILE).unwrap().name,
            "scene.file"
        );
        assert_eq!(by_name("nope"), None);
        assert_eq!(index_of("drive.amplitude"), Some(1));
        assert_eq!(index_of("mesh.particles"), Some(VARIABLES.len()));
        for (i, v) in VARIABLES.iter().enumerate() {
            assert_eq!(index_of(v.name), Some(i + 1));
            assert_eq!(by_vr(v.kind, v.vr), Some(v));
        }
    }

    #[test]
    fn crack_angle_range_contains_plus_minus_pi() {
        let a = by_name("crack.angle").unwrap();
        assert!(a.min.unwrap() <= -std::f64::consts::PI);
        assert!(a.max.unwrap() >= std::f64::consts::PI);
    }

    #[test]
    fn the_paper_scene_is_the_default() {
        let real = |n: &str| match by_name(n).unwrap().start {
            Some(Start::Real(x)) => x,
            s => panic!("{n}: {s:?}"),
        };
        assert_eq!(real("drive.amplitude"), 10.0e-9);
        assert_eq!(real("drive.frequency"), 1.0e6);
        assert_eq!(real("drive.cycles"), 5.0);
        assert_eq!(real("material.density"), 1600.0);
        assert_eq!(real("material.C11"), 125.5e9);
        assert_eq!(real("material.C13"), 8.0e9);
        assert_eq!(real("material.C33"), 15.1e9);
        assert_eq!(real("material.C55"), 6.5e9);
        assert_eq!(real("geometry.width"), 0.05);
        assert_eq!(real("geometry.height"), 0.1);
        assert_eq!(real("crack.length"), 0.002);
        assert_eq!(real("crack.x3"), 0.0375);
        // The paper's k' = 0.1 at Courant 0.3, as the physical stiffness
        // k = k' m / dt^2 at the default Courant 0.6.
        assert_eq!(real("solver.courant"), 0.6);
        assert!((real("crack.penalty") - 0.1 * (0.6f64 / 0.3).powi(2)).abs() < 1e-15);
        assert!((real("probe2.x3") - (real("crack.x3") - 0.01)).abs() < 1e-15);
    }
}
