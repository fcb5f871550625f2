//! mpscrack: nonlinear ultrasound in a cracked orthotropic solid by the MPS
//! particle method, exported as an FMI 2.0 Co-Simulation FMU.
//!
//! - [`engine`]: the physics (pure safe Rust, no FFI types).
//! - [`fmi2`]: the MpsCrack FMU: the model behind the FMI 2.0 variables and
//!   the 34 exported C functions (the crate's only `unsafe` code), on the
//!   generic layer of the `fmi-export` crate.

pub mod engine;
pub mod fmi2;
