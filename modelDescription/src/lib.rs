//! The MpsCrack interface: the single definition of the FMU's variables,
//! value references, capability flags and GUID, and the writers of
//! modelDescription.xml and of the FMU documentation generated from it.
//! [`transducer`] defines the second FMU of the workspace, Transducer.fmu,
//! written by the same writer.
//!
//! - [`variables`]: the table [`VARIABLES`], units, value-reference
//!   constants ([`vr`]) and look-ups.
//! - [`xml`]: modelDescription.xml ([`model_description_xml`], [`guid`]).
//! - [`docs`]: the Markdown variable table and documentation/index.html.
//! - [`transducer`]: the interface of Transducer.fmu.
#![forbid(unsafe_code)]

pub mod docs;
pub mod transducer;
pub mod variables;
pub mod xml;

pub use docs::{documentation_html, variables_markdown};
pub use variables::{
    by_name, by_vr, index_of, unit_by_name, vr, Causality, Initial, Kind, Start, Unit, Variability,
    Variable, UNITS, VARIABLES,
};
pub use xml::{
    fmt_real, guid, model_description_xml, Interface, DEFAULT_START_TIME, DEFAULT_STEP_SIZE,
    DEFAULT_STOP_TIME, LOG_CATEGORIES, MODEL_IDENTIFIER, MODEL_NAME,
};
