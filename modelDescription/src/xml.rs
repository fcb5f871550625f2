//! The FMI 2.0 modelDescription.xml writer.
//!
//! The structs below mirror fmi2ModelDescription.xsd (FMI 2.0.3) and are
//! serialized with quick-xml's serde serializer; attributes are the fields
//! renamed `@name`. Element order inside fmiModelDescription follows the
//! schema's sequence: CoSimulation, UnitDefinitions, (TypeDefinitions),
//! LogCategories, DefaultExperiment, (VendorAnnotations), ModelVariables,
//! ModelStructure. The output is pretty-printed and depends on nothing but
//! the variable table, so the GUID can be a hash of it.

use std::sync::OnceLock;

use quick_xml::se::{QuoteLevel, Serializer};
use serde::Serialize;

use crate::variables::{Causality, Initial, Kind, Start, Unit, Variable, UNITS, VARIABLES};

/// fmiModelDescription/@modelName.
pub const MODEL_NAME: &str = "MpsCrack";
/// CoSimulation/@modelIdentifier: the shared library is
/// `binaries/<platform>/MpsCrack.so` (.dll, .dylib).
pub const MODEL_IDENTIFIER: &str = "MpsCrack";
/// fmiModelDescription/@generationTool.
pub const GENERATION_TOOL: &str = "mpscrack";
/// fmiModelDescription/@description.
pub const MODEL_DESCRIPTION: &str =
    "Nonlinear ultrasound in a cracked orthotropic (unidirectional \
    CFRP) solid by the MPS particle method, with penalty contact between the crack faces \
    (Noguchi & Saitoh)";

/// DefaultExperiment/@startTime [s].
pub const DEFAULT_START_TIME: f64 = 0.0;
/// DefaultExperiment/@stopTime [s]: 55 us. The burst reaches point A on the
/// bottom face after 100 mm / 3.07 mm/us = 32.6 us and has passed it, with
/// the dispersive tail of a 0.25 mm lattice, by about 50 us.
pub const DEFAULT_STOP_TIME: f64 = 5.5e-5;
/// DefaultExperiment/@stepSize [s]: the preferred communication step, 20 ns
/// (50 samples per period of the 1 MHz drive).
pub const DEFAULT_STEP_SIZE: f64 = 2e-8;

/// The log categories, in the order of LogCategories: the standard ones,
/// then the model's own.
pub const LOG_CATEGORIES: &[&str] = &[
    "logEvents",
    "logStatusWarning",
    "logStatusDiscard",
    "logStatusError",
    "logStatusFatal",
    "logStatusPending",
    "logAll",
    "logProgress",
    "logScene",
    "logAdvice",
];

/// What differs between the FMUs this writer describes (MpsCrack,
/// Transducer): names, capability flags, units, log categories, the default
/// experiment and the variable table. Everything else in
/// modelDescription.xml is the same for both.
#[derive(Debug, Clone, Copy)]
pub struct Interface {
    /// fmiModelDescription/@modelName.
    pub model_name: &'static str,
    /// CoSimulation/@modelIdentifier.
    pub model_identifier: &'static str,
    /// fmiModelDescription/@description.
    pub description: &'static str,
    /// CoSimulation/@maxOutputDerivativeOrder.
    pub max_output_derivative_order: u32,
    /// The units the variables may use, in the order of UnitDefinitions
    /// (only those used are written).
    pub units: &'static [Unit],
    /// LogCategories, in order.
    pub log_categories: &'static [&'static str],
    /// The description of each of `log_categories`.
    pub log_category_description: fn(&str) -> Option<&'static str>,
    /// DefaultExperiment: start time, stop time, step size [s].
    pub default_experiment: [f64; 3],
    /// ModelVariables, in order.
    pub variables: &'static [Variable],
}

/// The MpsCrack FMU.
pub const MPSCRACK: Interface = Interface {
    model_name: MODEL_NAME,
    model_identifier: MODEL_IDENTIFIER,
    description: MODEL_DESCRIPTION,
    max_output_derivative_order: 0,
    units: UNITS,
    log_categories: LOG_CATEGORIES,
    log_category_description,
    default_experiment: [DEFAULT_START_TIME, DEFAULT_STOP_TIME, DEFAULT_STEP_SIZE],
    variables: VARIABLES,
};

/// The description of one of the standard log categories of FMI 2.0
/// (section 2.1.5), shared by every FMU of the project.
pub fn standard_log_category_description(name: &str) -> Option<&'static str> {
    Some(match name {
        "logEvents" => "Calls of the FMI functions and changes of the instance state",
        "logStatusWarning" => "Messages with status fmi2Warning",
        "logStatusDiscard" => "Messages with status fmi2Discard",
        "logStatusError" => "Messages with status fmi2Error",
        "logStatusFatal" => "Messages with status fmi2Fatal",
        "logStatusPending" => "Messages with status fmi2Pending",
        "logAll" => "All messages",
        _ => return None,
    })
}

/// The description of a log category of [`LOG_CATEGORIES`].
pub fn log_category_description(name: &str) -> Option<&'static str> {
    Some(match name {
        "logProgress" => "Progress of long communication steps",
        "logScene" => "The scene built at initialization: lattice, crack faces, time step",
        "logAdvice" => "Advice on the scene that changes nothing asked for (coarse spacing, the crack's line on the lattice), logged with fmi2OK",
        _ => return standard_log_category_description(name),
    })
}

/// Formats a Real for an xs:double attribute: the shortest text that parses
/// back to the same `f64`, in plain or scientific notation, whichever is
/// shorter (plain on a tie): `1e-8`, `0.025`, `1.255e11`, `1600`.
/// Non-finite values use the xs:double spellings `NaN`, `INF`, `-INF`.
pub fn fmt_real(x: f64) -> String {
    if x.is_nan() {
        return "NaN".to_string();
    }
    if x.is_infinite() {
        return if x > 0.0 { "INF" } else { "-INF" }.to_string();
    }
    // Both of Rust's formats print the shortest digits that round-trip.
    let plain = format!("{x}");
    let sci = format!("{x:e}");
    if sci.len() < plain.len() {
        sci
    } else {
        plain
    }
}

#[derive(Serialize)]
#[serde(rename = "fmiModelDescription")]
struct ModelDescription<'a> {
    #[serde(rename = "@fmiVersion")]
    fmi_version: &'static str,
    #[serde(rename = "@modelName")]
    model_name: &'static str,
    #[serde(rename = "@guid")]
    guid: &'a str,
    #[serde(rename = "@description")]
    description: &'static str,
    #[serde(rename = "@generationTool")]
    generation_tool: &'static str,
    #[serde(rename = "@variableNamingConvention")]
    variable_naming_convention: &'static str,
    #[serde(rename = "@numberOfEventIndicators")]
    number_of_event_indicators: u32,
    #[serde(rename = "CoSimulation")]
    co_simulation: CoSimulation,
    #[serde(rename = "UnitDefinitions", skip_serializing_if = "Option::is_none")]
    unit_definitions: Option<UnitDefinitions>,
    #[serde(rename = "LogCategories")]
    log_categories: LogCategories,
    #[serde(rename = "DefaultExperiment")]
    default_experiment: DefaultExperiment,
    #[serde(rename = "ModelVariables")]
    model_variables: ModelVariables<'a>,
    #[serde(rename = "ModelStructure")]
    model_structure: ModelStructure,
}

#[derive(Serialize)]
struct CoSimulation {
    #[serde(rename = "@modelIdentifier")]
    model_identifier: &'static str,
    #[serde(rename = "@needsExecutionTool")]
    needs_execution_tool: bool,
    #[serde(rename = "@canHandleVariableCommunicationStepSize")]
    can_handle_variable_communication_step_size: bool,
    #[serde(rename = "@canInterpolateInputs")]
    can_interpolate_inputs: bool,
    #[serde(rename = "@maxOutputDerivativeOrder")]
    max_output_derivative_order: u32,
    /// Spelled as in the FMI 2.0 schema.
    #[serde(rename = "@canRunAsynchronuously")]
    can_run_asynchronuously: bool,
    #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess")]
    can_be_instantiated_only_once_per_process: bool,
    #[serde(rename = "@canNotUseMemoryManagementFunctions")]
    can_not_use_memory_management_functions: bool,
    #[serde(rename = "@canGetAndSetFMUstate")]
    can_get_and_set_fmu_state: bool,
    #[serde(rename = "@canSerializeFMUstate")]
    can_serialize_fmu_state: bool,
    #[serde(rename = "@providesDirectionalDerivative")]
    provides_directional_derivative: bool,
}

const fn co_simulation(iface: &Interface) -> CoSimulation {
    CoSimulation {
        model_identifier: iface.model_identifier,
        needs_execution_tool: false,
        can_handle_variable_communication_step_size: true,
        can_interpolate_inputs: true,
        max_output_derivative_order: iface.max_output_derivative_order,
        can_run_asynchronuously: false,
        can_be_instantiated_only_once_per_process: false,
        can_not_use_memory_management_functions: true,
        can_get_and_set_fmu_state: true,
        can_serialize_fmu_state: true,
        provides_directional_derivative: false,
    }
}

#[derive(Serialize)]
struct UnitDefinitions {
    #[serde(rename = "Unit")]
    units: Vec<UnitXml>,
}

#[derive(Serialize)]
struct UnitXml {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "BaseUnit")]
    base_unit: BaseUnit,
}

/// Exponents of the SI base units; zero exponents (the schema default) are
/// left out.
#[derive(Serialize)]
struct BaseUnit {
    #[serde(rename = "@kg", skip_serializing_if = "Option::is_none")]
    kg: Option<i32>,
    #[serde(rename = "@m", skip_serializing_if = "Option::is_none")]
    m: Option<i32>,
    #[serde(rename = "@s", skip_serializing_if = "Option::is_none")]
    s: Option<i32>,
    #[serde(rename = "@A", skip_serializing_if = "Option::is_none")]
    a: Option<i32>,
    #[serde(rename = "@rad", skip_serializing_if = "Option::is_none")]
    rad: Option<i32>,
}

fn nonzero(e: i32) -> Option<i32> {
    (e != 0).then_some(e)
}

impl From<&Unit> for UnitXml {
    fn from(u: &Unit) -> Self {
        UnitXml {
            name: u.name,
            base_unit: BaseUnit {
                kg: nonzero(u.kg),
                m: nonzero(u.m),
                s: nonzero(u.s),
                a: nonzero(u.a),
                rad: nonzero(u.rad),
            },
        }
    }
}

#[derive(Serialize)]
struct LogCategories {
    #[serde(rename = "Category")]
    categories: Vec<Category>,
}

#[derive(Serialize)]
struct Category {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "@description")]
    description: &'static str,
}

#[derive(Serialize)]
struct DefaultExperiment {
    #[serde(rename = "@startTime")]
    start_time: String,
    #[serde(rename = "@stopTime")]
    stop_time: String,
    #[serde(rename = "@stepSize")]
    step_size: String,
}

#[derive(Serialize)]
struct ModelVariables<'a> {
    #[serde(rename = "ScalarVariable")]
    variables: Vec<ScalarVariable<'a>>,
}

#[derive(Serialize)]
struct ScalarVariable<'a> {
    #[serde(rename = "@name")]
    name: &'a str,
    #[serde(rename = "@valueReference")]
    value_reference: u32,
    #[serde(rename = "@description")]
    description: &'a str,
    #[serde(rename = "@causality")]
    causality: &'static str,
    #[serde(rename = "@variability")]
    variability: &'static str,
    #[serde(rename = "@initial", skip_serializing_if = "Option::is_none")]
    initial: Option<&'static str>,
    // Exactly one of the four is present (the schema's choice).
    #[serde(rename = "Real", skip_serializing_if = "Option::is_none")]
    real: Option<TypeAttrs<'a>>,
    #[serde(rename = "Integer", skip_serializing_if = "Option::is_none")]
    integer: Option<TypeAttrs<'a>>,
    #[serde(rename = "Boolean", skip_serializing_if = "Option::is_none")]
    boolean: Option<TypeAttrs<'a>>,
    #[serde(rename = "String", skip_serializing_if = "Option::is_none")]
    string: Option<TypeAttrs<'a>>,
}

/// The attributes of the type element; which ones a type may carry is
/// checked on the table (variables.rs tests), values are preformatted.
#[derive(Serialize, Default)]
struct TypeAttrs<'a> {
    #[serde(rename = "@unit", skip_serializing_if = "Option::is_none")]
    unit: Option<&'a str>,
    #[serde(rename = "@min", skip_serializing_if = "Option::is_none")]
    min: Option<String>,
    #[serde(rename = "@max", skip_serializing_if = "Option::is_none")]
    max: Option<String>,
    #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
    start: Option<String>,
}

#[derive(Serialize)]
struct ModelStructure {
    #[serde(rename = "Outputs", skip_serializing_if = "Option::is_none")]
    outputs: Option<Unknowns>,
    #[serde(rename = "InitialUnknowns", skip_serializing_if = "Option::is_none")]
    initial_unknowns: Option<Unknowns>,
}

#[derive(Serialize)]
struct Unknowns {
    #[serde(rename = "Unknown")]
    unknowns: Vec<Unknown>,
}

#[derive(Serialize)]
struct Unknown {
    #[serde(rename = "@index")]
    index: usize,
}

/// A bound of an Integer variable is stored as `f64` in the table; the
/// schema wants an xs:int.
fn fmt_bound(kind: Kind, b: f64) -> String {
    match kind {
        Kind::Integer => format!("{}", b as i64),
        _ => fmt_real(b),
    }
}

fn fmt_start(s: Start) -> String {
    match s {
        Start::Real(x) => fmt_real(x),
        Start::Integer(i) => i.to_string(),
        Start::Boolean(b) => b.to_string(),
        Start::String(s) => s.to_string(),
    }
}

fn scalar_variable(v: &Variable) -> ScalarVariable<'_> {
    let attrs = TypeAttrs {
        unit: v.unit,
        min: v.min.map(|b| fmt_bound(v.kind, b)),
        max: v.max.map(|b| fmt_bound(v.kind, b)),
        start: v.start.map(fmt_start),
    };
    let mut sv = ScalarVariable {
        name: v.name,
        value_reference: v.vr,
        description: v.description,
        causality: v.causality.as_str(),
        variability: v.variability.as_str(),
        initial: v.initial.map(Initial::as_str),
        real: None,
        integer: None,
        boolean: None,
        string: None,
    };
    match v.kind {
        Kind::Real => sv.real = Some(attrs),
        Kind::Integer => sv.integer = Some(attrs),
        Kind::Boolean => sv.boolean = Some(attrs),
        Kind::String => sv.string = Some(attrs),
    }
    sv
}

fn unknowns(indices: Vec<usize>) -> Option<Unknowns> {
    (!indices.is_empty()).then(|| Unknowns {
        unknowns: indices.into_iter().map(|index| Unknown { index }).collect(),
    })
}

/// The 1-based indices of the outputs of `vars`, in index order.
pub fn output_indices(vars: &[Variable]) -> Vec<usize> {
    (1..=vars.len())
        .filter(|&i| vars[i - 1].causality == Causality::Output)
        .collect()
}

/// The 1-based indices of ModelStructure/InitialUnknowns, in index order (as
/// the standard requires): outputs with initial approx or calculated, and
/// calculated parameters. (No Derivatives are exposed, so no states.)
pub fn initial_unknown_indices(vars: &[Variable]) -> Vec<usize> {
    (1..=vars.len())
        .filter(|&i| {
            let v = &vars[i - 1];
            match v.causality {
                Causality::Output => {
                    matches!(v.initial, Some(Initial::Approx | Initial::Calculated))
                }
                Causality::CalculatedParameter => true,
                _ => false,
            }
        })
        .collect()
}

/// Renders modelDescription.xml for the variables `vars` with the given
/// GUID text (an empty one for hashing).
pub fn render(vars: &[Variable], guid: &str) -> String {
    render_interface(&MPSCRACK, vars, guid)
}

/// Renders modelDescription.xml of `iface` with the variables `vars` (in
/// place of `iface.variables`, so tests can render variations) and the given
/// GUID text.
pub fn render_interface(iface: &Interface, vars: &[Variable], guid: &str) -> String {
    let used_units: Vec<UnitXml> = iface
        .units
        .iter()
        .filter(|u| vars.iter().any(|v| v.unit == Some(u.name)))
        .map(UnitXml::from)
        .collect();
    let md = ModelDescription {
        fmi_version: "2.0",
        model_name: iface.model_name,
        guid,
        description: iface.description,
        generation_tool: GENERATION_TOOL,
        variable_naming_convention: "structured",
        number_of_event_indicators: 0,
        co_simulation: co_simulation(iface),
        unit_definitions: (!used_units.is_empty()).then_some(UnitDefinitions { units: used_units }),
        log_categories: LogCategories {
            categories: iface
                .log_categories
                .iter()
                .map(|&name| Category {
                    name,
                    description: (iface.log_category_description)(name).unwrap_or(""),
                })
                .collect(),
        },
        default_experiment: DefaultExperiment {
            start_time: fmt_real(iface.default_experiment[0]),
            stop_time: fmt_real(iface.default_experiment[1]),
            step_size: fmt_real(iface.default_experiment[2]),
        },
        model_variables: ModelVariables {
            variables: vars.iter().map(scalar_variable).collect(),
        },
        model_structure: ModelStructure {
            outputs: unknowns(output_indices(vars)),
            initial_unknowns: unknowns(initial_unknown_indices(vars)),
        },
    };
    let mut body = String::new();
    let mut ser = Serializer::new(&mut body);
    ser.indent(' ', 2);
    ser.set_quote_level(QuoteLevel::Partial);
    // Serializing plain structs of strings and numbers into a String cannot
    // fail; a failure is a bug in the structs above, caught by every test.
    md.serialize(ser)
        .expect("modelDescription structs serialize to XML");
    let mut xml = String::with_capacity(body.len() + 64);
    xml.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    xml.push_str(&body);
    xml.push('\n');
    xml
}

/// FNV-1a, 64 bit, from the given offset basis.
fn fnv1a64(offset: u64, bytes: impl Iterator<Item = u8>) -> u64 {
    const PRIME: u64 = 0x0000_0100_0000_01b3;
    bytes.fold(offset, |h, b| (h ^ u64::from(b)).wrapping_mul(PRIME))
}

/// A 128-bit fingerprint of `text` formatted as a GUID,
/// `{xxxxxxxx-xxxx-xxxx-xxxx-xxxxxxxxxxxx}`: two FNV-1a 64 hashes with the
/// two halves of the FNV-128 offset basis, the second over the bytes in
/// reverse. Not cryptographic: it only has to change when the interface does.
pub fn fingerprint_guid(text: &str) -> String {
    let hi = fnv1a64(0x6c62_272e_07bb_0142, text.bytes());
    let lo = fnv1a64(0x62b8_2175_6295_c58d, text.bytes().rev());
    format!(
        "{{{:08x}-{:04x}-{:04x}-{:04x}-{:012x}}}",
        hi >> 32,
        (hi >> 16) & 0xffff,
        hi & 0xffff,
        lo >> 48,
        lo & 0xffff_ffff_ffff
    )
}

/// The GUID of the interface defined by `vars`: the fingerprint of its XML
/// rendered with an empty guid.
pub fn guid_for(vars: &[Variable]) -> String {
    fingerprint_guid(&render(vars, ""))
}

/// The GUID of `iface`: the fingerprint of its XML rendered with an empty
/// guid.
pub fn guid_of(iface: &Interface) -> String {
    fingerprint_guid(&render_interface(iface, iface.variables, ""))
}

/// modelDescription.xml of `iface`, with its GUID.
pub fn model_description_xml_of(iface: &Interface) -> String {
    render_interface(iface, iface.variables, &guid_of(iface))
}

/// modelDescription.xml for `vars`, with its GUID.
pub fn model_description_xml_for(vars: &[Variable]) -> String {
    render(vars, &guid_for(vars))
}

/// The GUID of this FMU (of [`VARIABLES`]); fmi2Instantiate compares the
/// importer's GUID with it.
pub fn guid() -> &'static str {
    static GUID: OnceLock<String> = OnceLock::new();
    GUID.get_or_init(|| guid_for(VARIABLES))
}

/// The modelDescription.xml of this FMU.
pub fn model_description_xml() -> String {
    render(VARIABLES, guid())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fmt_real_examples() {
        assert_eq!(fmt_real(1e-8), "1e-8");
        assert_eq!(fmt_real(0.25e-3), "2.5e-4");
        assert_eq!(fmt_real(0.025), "0.025");
        assert_eq!(fmt_real(0.1), "0.1");
        assert_eq!(fmt_real(0.0), "0");
        assert_eq!(fmt_real(100.0), "100");
        assert_eq!(fmt_real(1600.0), "1600");
        assert_eq!(fmt_real(1e6), "1e6");
        assert_eq!(fmt_real(125.5e9), "1.255e11");
        assert_eq!(fmt_real(-1e13), "-1e13");
        assert_eq!(fmt_real(4.5e-5), "4.5e-5");
        assert_eq!(fmt_real(f64::NAN), "NaN");
        assert_eq!(fmt_real(f64::INFINITY), "INF");
        assert_eq!(fmt_real(f64::NEG_INFINITY), "-INF");
    }

    fn assert_round_trip(x: f64) {
        let s = fmt_real(x);
        let back: f64 = s.parse().unwrap_or_else(|e| panic!("{s}: {e}"));
        assert_eq!(back.to_bits(), x.to_bits(), "{x:?} -> {s} -> {back:?}");
        assert!(s.len() <= format!("{x}").len(), "{s} longer than Display");
    }

    #[test]
    fn fmt_real_round_trips() {
        for x in [
            0.1,
            1.0 / 3.0,
            -2.0 / 3.0,
            f64::MIN_POSITIVE,
            f64::MAX,
            f64::MIN,
            f64::EPSILON,
            5e-324,
            -0.0,
            123456789.0,
            f64::from_bits(1e23_f64.to_bits() - 1),
            1e-3,
            9.99e-4,
            1e7,
            std::f64::consts::PI,
        ] {
            assert_round_trip(x);
        }
        // Pseudo-random bit patterns over the whole range (xorshift64*).
        let mut state = 0x9e37_79b9_7f4a_7c15_u64;
        for _ in 0..20_000 {
            state ^= state >> 12;
            state ^= state << 25;
            state ^= state >> 27;
            let x = f64::from_bits(state.wrapping_mul(0x2545_f491_4f6c_dd1d));
            if x.is_finite() {
                assert_round_trip(x);
            }
        }
        for v in VARIABLES {
            for x in [v.min, v.max].into_iter().flatten() {
                assert_round_trip(x);
            }
            if let Some(Start::Real(x)) = v.start {
                assert_round_trip(x);
            }
        }
    }

    #[test]
    fn guid_format() {
        let g = guid();
        assert_eq!(g.len(), 38, "{g}");
        assert!(g.starts_with('{') && g.ends_with('}'));
        let groups: Vec<usize> = g[1..37].split('-').map(str::len).collect();
        assert_eq!(groups, [8, 4, 4, 4, 12], "{g}");
        assert!(g[1..37].chars().all(|c| c == '-' || c.is_ascii_hexdigit()));
        assert!(std::ptr::eq(g, guid()), "computed once");
    }

    #[test]
    fn guid_is_stable_and_tracks_the_interface() {
        assert_eq!(guid(), guid_for(VARIABLES));
        let copy: Vec<Variable> = VARIABLES.to_vec();
        assert_eq!(guid_for(VARIABLES), guid_for(&copy));

        let base = guid_for(VARIABLES);
        let mut changed = VARIABLES.to_vec();
        changed[3].description = "Something else.";
        assert_ne!(guid_for(&changed), base, "description change");

        let mut changed = VARIABLES.to_vec();
        let i = changed
            .iter()
            .position(|v| v.name == "crack.length")
            .unwrap();
        changed[i].start = Some(Start::Real(0.003));
        assert_ne!(guid_for(&changed), base, "start value change");

        let mut changed = VARIABLES.to_vec();
        changed[0].vr = 2;
        assert_ne!(guid_for(&changed), base, "value reference change");

        let mut changed = VARIABLES.to_vec();
        changed.swap(1, 2);
        assert_ne!(guid_for(&changed), base, "order change");

        assert_ne!(guid_for(&VARIABLES[..VARIABLES.len() - 1]), base, "removal");
    }

    #[test]
    fn xml_is_deterministic_and_carries_the_guid() {
        let a = model_description_xml();
        assert_eq!(a, model_description_xml());
        assert!(a.starts_with("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<fmiModelDescription"));
        assert!(a.contains(&format!("guid=\"{}\"", guid())));
        assert_eq!(a.replace(guid(), ""), render(VARIABLES, ""));
    }

    #[test]
    fn every_log_category_has_a_description() {
        for c in LOG_CATEGORIES {
            assert!(log_category_description(c).is_some(), "{c}");
        }
        assert_eq!(log_category_description("logNope"), None);
    }

    #[test]
    fn structure_indices() {
        let outs = output_indices(VARIABLES);
        assert_eq!(outs.len(), 18);
        for &i in &outs {
            assert_eq!(VARIABLES[i - 1].causality, Causality::Output);
        }
        let init = initial_unknown_indices(VARIABLES);
        assert!(init.windows(2).all(|w| w[0] < w[1]), "ordered by index");
        assert_eq!(init.len(), outs.len() + 3);
    }
}
