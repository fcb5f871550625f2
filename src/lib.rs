//! mpscrack: nonlinear ultrasound in a cracked orthotropic solid by the MPS
//! particle method, exported as an FMI 2.0 Co-Simulation FMU.
//!
//! - [`engine`]: the physics (pure safe Rust, no FFI types).
//! - [`fmi2`]: the generic FMI 2.0 Co-Simulation export layer (the only
//!   `unsafe` code).

pub mod engine;
pub mod fmi2;
