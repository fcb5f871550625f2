//! The MpsCrack FMU: the engine bound to the generic FMI 2.0 layer.
//!
//! The 34 FMI 2.0 common and co-simulation functions are those of
//! [`fmi_export::export_fmi2!`], as for Transducer: each one line
//! delegating to the generic shim of `fmi_export::shim` for [`MpsCrack`].
//! The shims own the pointer checks, the call-sequence table, the logger
//! and the panic guard. The macro is the one list of the exports: the
//! committed header (MpsCrack.h) is cbindgen's reading of it (`fmu
//! header`), and `fmu build` checks that the library exports exactly them.

mod blob;
pub mod model;

pub use model::MpsCrack;

fmi_export::export_fmi2!(MpsCrack);
