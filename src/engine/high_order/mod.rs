//! Formulation 3: the exact orthotropic equations by high-order
//! summation-by-parts operators on the particle lattice (`operator.rs`),
//! on lines of particles with twins along the cracks (`layout.rs`), with
//! the SBP derivatives of `sbp.rs`.

pub mod layout;
pub mod operator;
pub mod sbp;

pub use layout::{Layout, RowCrack};
pub use operator::{HighOrder, Material};
