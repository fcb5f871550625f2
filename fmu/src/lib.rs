//! The `fmu` tool's library: build, import and run MpsCrack.fmu.
//!
//! - [`importer`]: a safe FMI 2.0 Co-Simulation importer (unzip, parse
//!   modelDescription.xml, load the .so, call by variable name).
//! - [`package`]: `fmu build` (cargo build + the .fmu archive).
//! - [`runner`]: `fmu run` (one co-simulation, probe.csv, summary.json).
//! - [`native`]: `fmu native` (the same on the engine directly).
//! - [`snapshots`]: `--snapshots` of run and paper (wavefield frames).
//! - [`paper`]: `fmu paper` (with/without crack, figures, harmonic table).
//! - [`report`]: `fmu report` (the accuracy/speed report).
//! - [`header`]: `fmu header` (the C header by cbindgen).

pub mod header;
pub mod importer;
pub mod native;
pub mod package;
pub mod paper;
pub mod report;
pub mod runner;
pub mod snapshots;
