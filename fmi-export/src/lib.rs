//! A generic FMI 2.0 Co-Simulation export layer.
pub mod model;
pub use model::*;
