//! The MPS crack engine: the method of PAPER.md, equation by equation.
//!
//! Data flows one way: [`scene::Scene`] (parameters) -> [`resolve`] (the
//! automatic choices made once) -> [`lattice`] and [`crack`] (particles,
//! faces) -> [`solver::Simulation`] (time steps, eq. 1-10) ->
//! [`solver::Outputs`] (probes) -> [`analysis`] (spectra).
#![forbid(unsafe_code)]

pub mod analysis;
pub mod boundary;
pub mod crack;
pub mod exact;
pub mod high_order;
pub mod hyper;
pub mod irregular;
pub mod kernel;
pub mod lattice;
pub mod leap;
pub mod operators;
pub mod resolve;
pub mod run;
pub mod scene;
pub mod solver;
pub mod stencil;
pub mod verify;

pub use scene::Scene;
pub use solver::{EngineError, Outputs, Simulation};
