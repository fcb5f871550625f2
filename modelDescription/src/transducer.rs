//! The Transducer interface: the single definition of the variables, units,
//! log categories and GUID of `Transducer.fmu`, a piezoelectric transducer
//! (transmitter or, with `transducer.mode = 2`, receiver) as a
//! Butterworth-Van Dyke (BVD) equivalent circuit, and its
//! modelDescription.xml and documentation, written by the same writer as
//! MpsCrack's ([`crate::xml::render_interface`]).
//!
//! The circuit: a voltage source `source.voltage` with internal resistance
//! `source.resistance` drives the terminals of the transducer, the static
//! capacitance `bvd.C0` in parallel with the motional branch `bvd.R1`,
//! `bvd.L1`, `bvd.C1` in series. The motional current i_m is the face
//! velocity times the force factor N (`bvd.forceFactor`, C/m = N/V):
//! v = i_m / N, and the face displacement is x = q1 / N, q1 the charge on
//! C1. Value references follow MpsCrack's convention: inputs from 1,
//! outputs from 100, parameters from 200, calculated parameters from 300.

use std::sync::OnceLock;

use crate::docs::{esc, variable_table, STYLE};
use crate::variables::{
    calculated, electrical_unit, input_real, output_real, param_int, param_real, Causality, Kind,
    Unit, Variable,
};
use crate::xml::{
    fmt_real, guid_of, render_interface, standard_log_category_description, Interface,
};

/// fmiModelDescription/@modelName and CoSimulation/@modelIdentifier.
pub const MODEL_IDENTIFIER: &str = "Transducer";

/// The log categories: the standard ones and the model's own.
pub const LOG_CATEGORIES: &[&str] = &[
    "logEvents",
    "logStatusWarning",
    "logStatusDiscard",
    "logStatusError",
    "logStatusFatal",
    "logStatusPending",
    "logAll",
    "logCircuit",
];

fn log_category_description(name: &str) -> Option<&'static str> {
    match name {
        "logCircuit" => Some(
            "The circuit at initialization: resonance frequencies, quality factor, time constants",
        ),
        _ => standard_log_category_description(name),
    }
}

/// DefaultExperiment: 20 us in steps of 10 ns (100 samples per period of
/// the 1 MHz resonance).
pub const DEFAULT_EXPERIMENT: [f64; 3] = [0.0, 2e-5, 1e-8];

/// The units of the variables (SI; exponents of kg, m, s, A).
pub const UNITS: &[Unit] = &[
    electrical_unit("m", 0, 1, 0, 0),
    electrical_unit("m/s", 0, 1, -1, 0),
    electrical_unit("V", 1, 2, -3, -1),
    electrical_unit("A", 0, 0, 0, 1),
    electrical_unit("Ohm", 1, 2, -3, -2),
    electrical_unit("F", -1, -2, 4, 2),
    electrical_unit("H", 1, 2, -2, -2),
    electrical_unit("C/m", 0, -1, 1, 1),
    electrical_unit("Hz", 0, 0, -1, 0),
    electrical_unit("1", 0, 0, 0, 0),
    electrical_unit("N/m", 1, 0, -2, 0),
    electrical_unit("kg/(m2.s)", 1, -2, -1, 0),
];

/// The value references, by variable name.
pub mod vr {
    // input
    pub const SOURCE_VOLTAGE: u32 = 1;
    pub const LOAD_FORCE: u32 = 2;
    pub const RECEIVE_VELOCITY: u32 = 3;
    // outputs
    pub const FACE_X: u32 = 100;
    pub const FACE_V: u32 = 101;
    pub const SOURCE_CURRENT: u32 = 102;
    pub const BVD_VOLTAGE: u32 = 103;
    pub const BVD_MOTIONAL_CURRENT: u32 = 104;
    pub const FACE_U3: u32 = 105;
    // parameters: source
    pub const SOURCE_RESISTANCE: u32 = 200;
    pub const SOURCE_BURST_AMPLITUDE: u32 = 201;
    pub const SOURCE_BURST_FREQUENCY: u32 = 202;
    pub const SOURCE_BURST_CYCLES: u32 = 203;
    // parameters: circuit
    pub const BVD_C0: u32 = 210;
    pub const BVD_R1: u32 = 211;
    pub const BVD_L1: u32 = 212;
    pub const BVD_C1: u32 = 213;
    pub const BVD_FORCE_FACTOR: u32 = 214;
    // parameters: load
    pub const LOAD_DEPTH: u32 = 220;
    // parameters: mode and receiver
    pub const TRANSDUCER_MODE: u32 = 230;
    pub const RECEIVE_RESISTANCE: u32 = 231;
    pub const RECEIVE_WIDTH: u32 = 232;
    pub const SPECIMEN_IMPEDANCE: u32 = 233;
    // calculated parameters
    pub const BVD_SERIES_RESONANCE: u32 = 300;
    pub const BVD_PARALLEL_RESONANCE: u32 = 301;
    pub const BVD_QUALITY_FACTOR: u32 = 302;
    pub const RECEIVE_RADIATION_RESISTANCE: u32 = 303;
}

/// The values of `transducer.mode`.
pub mod mode {
    /// The transmitter: source.voltage behind source.resistance drives
    /// the face (the FMU of before, bit for bit).
    pub const TRANSMIT: i32 = 1;
    /// The receiver: the face bonded to the specimen, the free-surface
    /// velocity receive.velocity in, the terminals across
    /// receive.resistance.
    pub const RECEIVE: i32 = 2;
}

/// The defaults: a 1 MHz contact transducer (docs/transducer.md explains the
/// choice). f_s = 1/(2 pi sqrt(L1 C1)) = 1.000006 MHz, f_p = f_s sqrt(1 +
/// C1/C0) = 1.1547 MHz (k_eff = 0.5), Q = sqrt(L1/C1)/R1 = 6.37; 10 V at
/// 1 MHz through 50 Ohm move the face by 10.3 nm in the steady state.
pub mod defaults {
    pub const SOURCE_RESISTANCE: f64 = 50.0;
    /// No internal burst: the source is source.voltage alone.
    pub const BURST_AMPLITUDE: f64 = 0.0;
    pub const BURST_FREQUENCY: f64 = 1e6;
    pub const BURST_CYCLES: f64 = 5.0;
    pub const C0: f64 = 1.5e-9;
    pub const R1: f64 = 50.0;
    pub const L1: f64 = 50.66e-6;
    pub const C1: f64 = 0.5e-9;
    pub const FORCE_FACTOR: f64 = 1.5;
    /// The aperture's depth across the 2D plane [m]: the 19 mm disc's
    /// diameter.
    pub const LOAD_DEPTH: f64 = 0.019;
    pub const MODE: i32 = super::mode::TRANSMIT;
    /// The receiver's load: 1 MOhm, a high-impedance amplifier input
    /// (practically open at 1 MHz, where 1 / (w C0) = 106 Ohm).
    pub const RECEIVE_RESISTANCE: f64 = 1e6;
    /// The aperture's width [m]: pi d / 4 for the 19 mm disc, so that
    /// receive.width x load.depth is the disc's area pi d^2 / 4 =
    /// 2.835e-4 m^2.
    pub const RECEIVE_WIDTH: f64 = std::f64::consts::FRAC_PI_4 * 0.019;
    /// The specimen's characteristic impedance rho c_P [kg/(m^2 s)] of the
    /// paper's CFRP through its thickness: rho = 1600 kg/m^3, c_P =
    /// sqrt(C33 / rho) = sqrt(15.1 GPa / 1600 kg/m^3) = 3072 m/s, rho c_P =
    /// sqrt(C33 rho) = 4.915e6 kg/(m^2 s).
    pub const SPECIMEN_IMPEDANCE: f64 = 4.915282e6;
}

/// Every variable, in the order of ModelVariables.
pub const VARIABLES: &[Variable] = &[
    input_real(
        "source.voltage",
        vr::SOURCE_VOLTAGE,
        "V",
        0.0,
        "Open-circuit voltage V [V] of the source driving the transducer; within a communication \
         step it is interpolated linearly from its derivative (fmi2SetRealInputDerivatives, \
         order 1), held constant without one.",
    ),
    input_real(
        "load.force",
        vr::LOAD_FORCE,
        "N/m",
        0.0,
        "Load [N/m] (per unit depth) of the specimen on the radiating face, positive when it \
         pushes the face back (against face.x, out of the specimen): MpsCrack's drive.force \
         as it is. Times load.depth it is the force F [N] the motional branch feels through \
         the force factor, as the voltage F / N against the current (L1 di_m/dt = v_t - R1 \
         i_m - q1 / C1 - F / N); F face.v is the power delivered to the specimen. \
         Interpolated within a step from its derivative (order 1) like source.voltage; 0 (the \
         default) = no load beyond bvd.R1. In receive mode (transducer.mode = 2) it acts on top \
         of the specimen's force computed from receive.velocity.",
    ),
    input_real(
        "receive.velocity",
        vr::RECEIVE_VELOCITY,
        "m/s",
        0.0,
        "Receive mode (transducer.mode = 2): the free-surface velocity v_f [m/s] of the specimen \
         at the aperture, the velocity the surface would have without the transducer, positive \
         along face.x (out of the transducer, into the specimen): MpsCrack's probe.v3 as it is \
         for a receiver on the bottom face. The specimen's force on the face is then F = Z_s A \
         (face.v - v_f), Z_s = specimen.impedance, A = receive.width x load.depth: the blocked \
         force Z_s A v_f behind the radiation resistance Z_s A / N^2. Interpolated within a \
         step from its derivative (order 1) like source.voltage. Ignored in transmit mode.",
    ),
    output_real(
        "face.x",
        vr::FACE_X,
        "m",
        "Displacement x [m] of the radiating face, positive out of the transducer (into the \
         specimen): x = q1 / N, q1 the charge on bvd.C1 and N bvd.forceFactor. Its derivative \
         (order 1) is face.v.",
    ),
    output_real(
        "face.v",
        vr::FACE_V,
        "m/s",
        "Velocity v [m/s] of the radiating face, the derivative of face.x: v = i_m / N, i_m the \
         motional current. Its derivative (order 1) is the face acceleration.",
    ),
    output_real(
        "face.u3",
        vr::FACE_U3,
        "m",
        "-face.x [m]: the face displacement along MpsCrack's x3 (upwards) for a transmitter on \
         the top face of the plate, i.e. MpsCrack's drive.amplitude in direct drive, for \
         importers that do not apply the linear transformation of a connection (fmpy's SSP). \
         Its derivative (order 1) is -face.v.",
    ),
    output_real(
        "source.current",
        vr::SOURCE_CURRENT,
        "A",
        "Current [A] delivered by the source into the transducer terminals (through C0 and the \
         motional branch); in receive mode the current from receive.resistance (with \
         source.voltage in series, 0 by default) into the terminals, (source.voltage - \
         bvd.voltage) / receive.resistance.",
    ),
    output_real(
        "bvd.voltage",
        vr::BVD_VOLTAGE,
        "V",
        "Voltage [V] across the transducer terminals (across bvd.C0); equal to source.voltage \
         when source.resistance = 0. In receive mode the received voltage across \
         receive.resistance.",
    ),
    output_real(
        "bvd.motionalCurrent",
        vr::BVD_MOTIONAL_CURRENT,
        "A",
        "Current i_m [A] in the motional branch R1-L1-C1.",
    ),
    param_real(
        "source.resistance",
        vr::SOURCE_RESISTANCE,
        "Ohm",
        defaults::SOURCE_RESISTANCE,
        0.0,
        1e12,
        "Internal resistance Rs [Ohm] of the voltage source; 0 = an ideal source (the terminals \
         follow source.voltage), 1e12 = practically open.",
    ),
    param_real(
        "source.burstAmplitude",
        vr::SOURCE_BURST_AMPLITUDE,
        "V",
        defaults::BURST_AMPLITUDE,
        0.0,
        1e6,
        "Amplitude A [V] of an internal tone burst added to source.voltage: A sin(2 pi f t) for \
         0 <= t <= n / f, t the time since the start time, f = source.burstFrequency, n = \
         source.burstCycles; within a step interpolated from its value and derivative at the \
         step's start, as source.voltage is from its derivative. 0 (the default) = no burst. \
         For a system without a signal source (an SSP file).",
    ),
    param_real(
        "source.burstFrequency",
        vr::SOURCE_BURST_FREQUENCY,
        "Hz",
        defaults::BURST_FREQUENCY,
        1.0,
        1e12,
        "Frequency f [Hz] of the internal tone burst (source.burstAmplitude).",
    ),
    param_real(
        "source.burstCycles",
        vr::SOURCE_BURST_CYCLES,
        "1",
        defaults::BURST_CYCLES,
        0.0,
        1e6,
        "Number of cycles n of the internal tone burst (source.burstAmplitude), its duration \
         n / source.burstFrequency.",
    ),
    param_real(
        "bvd.C0",
        vr::BVD_C0,
        "F",
        defaults::C0,
        1e-15,
        1.0,
        "Static (clamped) capacitance C0 [F] of the piezoelectric element, in parallel with the \
         motional branch.",
    ),
    param_real(
        "bvd.R1",
        vr::BVD_R1,
        "Ohm",
        defaults::R1,
        1e-6,
        1e9,
        "Motional resistance R1 [Ohm]: mechanical losses and the acoustic load of the specimen \
         and the backing, seen on the electrical side; with the specimen's load coupled through \
         load.force, the losses and the backing only (docs/transducer.md).",
    ),
    param_real(
        "bvd.L1",
        vr::BVD_L1,
        "H",
        defaults::L1,
        1e-12,
        1e3,
        "Motional inductance L1 [H]: the vibrating mass seen on the electrical side.",
    ),
    param_real(
        "bvd.C1",
        vr::BVD_C1,
        "F",
        defaults::C1,
        1e-18,
        1.0,
        "Motional capacitance C1 [F]: the compliance of the element seen on the electrical side.",
    ),
    param_real(
        "bvd.forceFactor",
        vr::BVD_FORCE_FACTOR,
        "C/m",
        defaults::FORCE_FACTOR,
        1e-9,
        1e9,
        "Electromechanical turns ratio (force factor) N [C/m = N/V]: the motional current is N \
         times the face velocity, i_m = N v.",
    ),
    param_real(
        "load.depth",
        vr::LOAD_DEPTH,
        "m",
        defaults::LOAD_DEPTH,
        1e-9,
        1e3,
        "Depth D [m] of the aperture across the 2D plane: load.force [N/m] times D is the \
         force [N] on the face (a 2D aperture of width W and depth D has the area W D).",
    ),
    param_int(
        "transducer.mode",
        vr::TRANSDUCER_MODE,
        defaults::MODE,
        1,
        2,
        "1 = transmit: source.voltage behind source.resistance drives the terminals, the face \
         moves (face.x, face.v). 2 = receive: the face is bonded to a specimen whose \
         free-surface velocity is receive.velocity; the terminals are across \
         receive.resistance (in series with source.voltage, 0 by default) and bvd.voltage is \
         the received voltage; the specimen's characteristic impedance specimen.impedance over \
         the aperture receive.width x load.depth loads the motional branch.",
    ),
    param_real(
        "receive.resistance",
        vr::RECEIVE_RESISTANCE,
        "Ohm",
        defaults::RECEIVE_RESISTANCE,
        1e-3,
        1e12,
        "Receive mode: the load resistance R_L [Ohm] across the terminals (the receiver's input \
         resistance), in parallel with bvd.C0; 1e12 = practically open (the open-circuit \
         voltage within 1e-9 at 1 MHz for the default C0).",
    ),
    param_real(
        "receive.width",
        vr::RECEIVE_WIDTH,
        "m",
        defaults::RECEIVE_WIDTH,
        1e-9,
        1e3,
        "Receive mode: the aperture's width W [m] in the 2D plane; the aperture's area is A = \
         W x load.depth. The default pi d / 4 with load.depth = d = 19 mm gives the disc's \
         area pi d^2 / 4.",
    ),
    param_real(
        "specimen.impedance",
        vr::SPECIMEN_IMPEDANCE,
        "kg/(m2.s)",
        defaults::SPECIMEN_IMPEDANCE,
        1.0,
        1e9,
        "Receive mode: the characteristic impedance Z_s = rho c [kg/(m^2 s) = Rayl] of the \
         specimen for the wave arriving at the aperture (plane longitudinal wave at normal \
         incidence); the default 4.915e6 is the paper's CFRP through its thickness, rho = \
         1600 kg/m^3, c_P = sqrt(C33 / rho) = 3072 m/s.",
    ),
    calculated(
        "bvd.seriesResonance",
        vr::BVD_SERIES_RESONANCE,
        Kind::Real,
        Some("Hz"),
        "Series (motional) resonance frequency f_s = 1 / (2 pi sqrt(L1 C1)) [Hz].",
    ),
    calculated(
        "bvd.parallelResonance",
        vr::BVD_PARALLEL_RESONANCE,
        Kind::Real,
        Some("Hz"),
        "Parallel (anti-) resonance frequency f_p = f_s sqrt(1 + C1 / C0) [Hz].",
    ),
    calculated(
        "bvd.qualityFactor",
        vr::BVD_QUALITY_FACTOR,
        Kind::Real,
        Some("1"),
        "Quality factor Q = sqrt(L1 / C1) / R1 [1] of the motional branch at f_s.",
    ),
    calculated(
        "receive.radiationResistance",
        vr::RECEIVE_RADIATION_RESISTANCE,
        Kind::Real,
        Some("Ohm"),
        "Receive mode: the specimen's radiation resistance seen in the motional branch, Z_s A / \
         N^2 [Ohm] (A = receive.width x load.depth, N = bvd.forceFactor), in series with bvd.R1.",
    ),
];

/// The Transducer FMU.
pub const INTERFACE: Interface = Interface {
    model_name: MODEL_IDENTIFIER,
    model_identifier: MODEL_IDENTIFIER,
    description: "A piezoelectric transducer as a Butterworth-Van Dyke equivalent circuit \
                  (C0 in parallel with R1-L1-C1, force factor N): transmit mode, the face \
                  displacement and velocity for a voltage input; receive mode, the voltage \
                  for the specimen's free-surface velocity at the aperture",
    max_output_derivative_order: 1,
    units: UNITS,
    log_categories: LOG_CATEGORIES,
    log_category_description,
    default_experiment: DEFAULT_EXPERIMENT,
    variables: VARIABLES,
};

/// The variable of a kind and value reference.
pub fn by_vr(kind: Kind, vr: u32) -> Option<&'static Variable> {
    VARIABLES.iter().find(|v| v.kind == kind && v.vr == vr)
}

/// The variable of a name.
pub fn by_name(name: &str) -> Option<&'static Variable> {
    VARIABLES.iter().find(|v| v.name == name)
}

/// The GUID of Transducer.fmu (a fingerprint of its XML).
pub fn guid() -> &'static str {
    static GUID: OnceLock<String> = OnceLock::new();
    GUID.get_or_init(|| guid_of(&INTERFACE))
}

/// modelDescription.xml of Transducer.fmu.
pub fn model_description_xml() -> String {
    render_interface(&INTERFACE, VARIABLES, guid())
}

/// The self-contained documentation/index.html of Transducer.fmu.
pub fn documentation_html() -> String {
    let mut out = format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <title>{id} - FMI 2.0 Co-Simulation FMU</title>\n<style>\n{STYLE}\n</style>\n\
         </head>\n<body>\n<h1>{id}</h1>\n\
         <p>An FMI 2.0 Co-Simulation FMU (model identifier <code>{id}</code>): a piezoelectric \
         ultrasonic transducer as a Butterworth-Van Dyke equivalent circuit; as a transmitter \
         (the default) driven by a voltage, giving the displacement and velocity of its \
         radiating face, as a receiver the voltage for the specimen's surface velocity. It is the \
         upstream part of MpsCrack.fmu in its direct drive mode (<code>drive.mode = 2</code>): \
         <code>face.x</code> (with the sign turned to MpsCrack's u3) feeds \
         <code>drive.amplitude</code>, <code>face.v</code> its input derivative.</p>\n",
        id = esc(MODEL_IDENTIFIER),
    );
    out.push_str(
        "<h2>The circuit</h2>\n\
         <pre>  V(t) --[ Rs ]--+----------+\n                 |          |\n                 C0         R1\n\
         \x20                |          L1\n                 |          C1   i_m = N v\n\
         \x20                +----------+</pre>\n\
         <p>State: the charge q1 on C1, the motional current i_m and the terminal voltage v_t \
         (for Rs &gt; 0):</p>\n\
         <pre>dq1/dt  = i_m\nL1 di_m/dt = v_t - R1 i_m - q1 / C1\n\
         C0 dv_t/dt = (V - v_t) / Rs - i_m        (Rs = 0: v_t = V)</pre>\n\
         <p>The face velocity is v = i_m / N and the displacement x = q1 / N (N the force \
         factor, C/m). The specimen's load on the face is the input load.force (per unit \
         depth, times load.depth), felt as the voltage F / N in the motional branch; 0 (the \
         default) leaves the load folded into R1. Each communication step is integrated exactly for an \
         input that is linear within the step (the matrix exponential of the linear system \
         with a first-order-hold input, in units of the series resonance), so the results do \
         not depend on the step size for such inputs and the scheme is stable for every \
         step.</p>\n\
         <p>The terminal impedance is Z = 1/(j w C0) || (R1 + j w L1 + 1/(j w C1)); series \
         resonance f_s = 1/(2 pi sqrt(L1 C1)), parallel resonance f_p = f_s sqrt(1 + C1/C0), \
         reported as calculated parameters with the quality factor.</p>\n\
         <h2>Receive mode</h2>\n\
         <p>With <code>transducer.mode = 2</code> the face is bonded to the specimen and \
         <code>receive.velocity</code> is the free-surface velocity v_f there. For a plane wave \
         the specimen acts on the face as the blocked force Z_s A v_f behind its radiation \
         impedance Z_s A (Z_s = <code>specimen.impedance</code>, A = <code>receive.width</code> \
         x <code>load.depth</code>): in the circuit the voltage Z_s A v_f / N in the motional \
         branch and the resistance Z_s A / N^2 in series with R1; the terminals are across \
         <code>receive.resistance</code> R_L, in parallel with C0. <code>bvd.voltage</code> is \
         the received voltage, V / v_f = -(Z_s A / N) Z_e / (Z_e + Z_m'), Z_e = R_L || 1/(j w \
         C0), Z_m' = R1 + Z_s A / N^2 + j w L1 + 1/(j w C1).</p>\n\
         <h2>Output derivatives</h2>\n\
         <p>fmi2GetRealOutputDerivatives gives, at order 1, d(face.x)/dt = face.v and \
         d(face.v)/dt, the face acceleration.</p>\n",
    );
    out.push_str("<h2>Variables</h2>\n");
    for (title, causality, intro) in [
        (
            "Inputs",
            Causality::Input,
            "Continuous; interpolated linearly within a step from their derivatives.",
        ),
        (
            "Outputs",
            Causality::Output,
            "Continuous, available at every communication point.",
        ),
        (
            "Parameters",
            Causality::Parameter,
            "Fixed: set before fmi2ExitInitializationMode; values outside the range are refused.",
        ),
        (
            "Calculated parameters",
            Causality::CalculatedParameter,
            "Computed at initialization.",
        ),
    ] {
        variable_table(&mut out, VARIABLES, title, causality, intro);
    }
    let [start, stop, step] = DEFAULT_EXPERIMENT;
    out.push_str(&format!(
        "<h2>Default experiment</h2>\n<p>Start time {} s, stop time {} s, communication step \
         {} s.</p>\n<h2>Log categories</h2>\n<ul>\n",
        fmt_real(start),
        fmt_real(stop),
        fmt_real(step)
    ));
    for c in LOG_CATEGORIES {
        out.push_str(&format!(
            "<li><code>{}</code>: {}</li>\n",
            esc(c),
            esc(log_category_description(c).unwrap_or(""))
        ));
    }
    out.push_str(&format!(
        "</ul>\n<p class=\"small\">Generated from the interface definition; GUID {}.</p>\n\
         </body>\n</html>\n",
        esc(guid())
    ));
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::variables::Start;
    use std::collections::HashSet;

    #[test]
    fn names_and_value_references_are_unique() {
        let names: HashSet<_> = VARIABLES.iter().map(|v| v.name).collect();
        let vrs: HashSet<_> = VARIABLES.iter().map(|v| v.vr).collect();
        assert_eq!(names.len(), VARIABLES.len());
        assert_eq!(vrs.len(), VARIABLES.len());
    }

    #[test]
    fn value_references_are_grouped_by_causality() {
        for v in VARIABLES {
            let range = match v.causality {
                Causality::Input => 1..100,
                Causality::Output => 100..200,
                Causality::Parameter => 200..300,
                Causality::CalculatedParameter => 300..400,
                _ => panic!("{}: unexpected causality", v.name),
            };
            assert!(range.contains(&v.vr), "{} has vr {}", v.name, v.vr);
        }
    }

    #[test]
    fn starts_lie_within_ranges_and_units_are_defined() {
        for v in VARIABLES {
            let x = match v.start {
                Some(Start::Real(x)) => Some(x),
                Some(Start::Integer(i)) => Some(i as f64),
                _ => None,
            };
            if let Some(x) = x {
                assert!(v.min.is_none_or(|lo| x >= lo), "{}", v.name);
                assert!(v.max.is_none_or(|hi| x <= hi), "{}", v.name);
            }
            if v.kind == Kind::Integer {
                // transducer.mode, the one Integer: no unit.
                assert!(v.unit.is_none(), "{}", v.name);
                continue;
            }
            let u = v.unit.expect("every Transducer Real variable has a unit");
            assert!(UNITS.iter().any(|d| d.name == u), "{}: unit {u}", v.name);
        }
        for u in UNITS {
            assert!(
                VARIABLES.iter().any(|v| v.unit == Some(u.name)),
                "{} unused",
                u.name
            );
        }
    }

    #[test]
    fn units_are_dimensionally_consistent() {
        let dim = |n: &str| {
            let u = UNITS.iter().find(|u| u.name == n).unwrap();
            [u.kg, u.m, u.s, u.a]
        };
        let mul = |a: [i32; 4], b: [i32; 4]| [a[0] + b[0], a[1] + b[1], a[2] + b[2], a[3] + b[3]];
        // V = Ohm A; Ohm F = s; H / Ohm = s; (C/m) (m/s) = A.
        assert_eq!(dim("V"), mul(dim("Ohm"), dim("A")));
        assert_eq!(mul(dim("Ohm"), dim("F")), [0, 0, 1, 0]);
        assert_eq!(dim("H"), mul(dim("Ohm"), [0, 0, 1, 0]));
        assert_eq!(mul(dim("C/m"), dim("m/s")), dim("A"));
        // Z_s A / N^2 is a resistance: kg/(m^2 s) m^2 = (C/m)^2 Ohm.
        assert_eq!(
            mul(dim("kg/(m2.s)"), [0, 2, 0, 0]),
            mul(mul(dim("C/m"), dim("C/m")), dim("Ohm"))
        );
    }

    #[test]
    fn receiver_defaults_are_the_disc_on_the_papers_cfrp() {
        // rho c_P = sqrt(C33 rho) with the paper's C33 = 15.1 GPa, rho =
        // 1600 kg/m^3; the aperture W D is the 19 mm disc's area.
        let z = (15.1e9_f64 * 1600.0).sqrt();
        assert!((defaults::SPECIMEN_IMPEDANCE / z - 1.0).abs() < 1e-6, "{z}");
        let area = defaults::RECEIVE_WIDTH * defaults::LOAD_DEPTH;
        let disc = std::f64::consts::PI / 4.0 * 0.019_f64.powi(2);
        assert!((area / disc - 1.0).abs() < 1e-12);
        assert_eq!(by_name("transducer.mode").unwrap().kind, Kind::Integer);
    }

    #[test]
    fn defaults_are_a_1_mhz_transducer() {
        use std::f64::consts::PI;
        let fs = 1.0 / (2.0 * PI * (defaults::L1 * defaults::C1).sqrt());
        assert!((fs / 1e6 - 1.0).abs() < 1e-5, "{fs}");
        let q = (defaults::L1 / defaults::C1).sqrt() / defaults::R1;
        assert!((2.0..20.0).contains(&q), "{q}");
    }

    #[test]
    fn xml_carries_guid_electrical_units_and_derivative_order() {
        let xml = model_description_xml();
        assert!(xml.contains(&format!("guid=\"{}\"", guid())));
        assert!(xml.contains("modelIdentifier=\"Transducer\""));
        assert!(xml.contains("maxOutputDerivativeOrder=\"1\""));
        assert!(xml.contains("<Unit name=\"V\">"));
        assert!(xml.contains("<BaseUnit kg=\"1\" m=\"2\" s=\"-3\" A=\"-1\"/>"));
        assert_ne!(guid(), crate::xml::guid());
    }

    #[test]
    fn html_is_self_contained_and_lists_every_variable() {
        let html = documentation_html();
        for forbidden in ["<script", "<link", "http://", "https://", "src="] {
            assert!(!html.contains(forbidden), "{forbidden}");
        }
        for v in VARIABLES {
            assert!(
                html.contains(&format!("<code>{}</code>", v.name)),
                "{}",
                v.name
            );
        }
        assert!(html.contains(guid()));
    }
}
