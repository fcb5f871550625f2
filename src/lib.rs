//! mpscrack: nonlinear ultrasound in a cracked orthotropic solid by the MPS
//! particle method, exported as an FMI 2.0 Co-Simulation FMU.
//!
//! - [`engine`]: the physics (pure safe Rust, no FFI types).
//! - [`fmi2`]: the MpsCrack FMU: the model behind the FMI 2.0 variables and
//!   the 34 exported C functions, on the generic layer of the `fmi-export`
//!   crate.
//! - [`simd`]: runtime dispatch of the sweeps to AVX2 / AVX-512 code.
//!
//! `unsafe` code is only in the FMI exports and in [`simd`]'s guarded
//! calls of `#[target_feature]` functions.

pub mod engine;
pub mod fmi2;
pub mod simd;
