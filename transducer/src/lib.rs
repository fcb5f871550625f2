//! Transducer.fmu: a piezoelectric ultrasonic transmitter as a
//! Butterworth-Van Dyke equivalent circuit, an FMI 2.0 Co-Simulation FMU on
//! the generic export layer (`fmi-export`), the upstream model of
//! MpsCrack.fmu in its direct drive mode.
//!
//! - [`bvd`]: the circuit, its impedance and its exact discretisation (pure
//!   Rust, no FMI);
//! - [`model`]: the [`fmi_export::Fmi2Model`] behind the variables of
//!   `model_description::transducer`;
//! - the 34 FMI 2.0 functions, exported by [`fmi_export::export_fmi2!`]
//!   (the only `unsafe` is inside the layer).
//!
//! The circuit, the choice of the defaults and the verification figures:
//! docs/transducer.md.
#![deny(unsafe_op_in_unsafe_fn)]

pub mod bvd;
pub mod model;

pub use model::Transducer;

fmi_export::export_fmi2!(Transducer);
