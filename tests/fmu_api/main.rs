//! The MpsCrack FMU driven through its C symbols the way importers do: the
//! built cdylib is loaded with libloading (see tests/fmu_common) and every
//! call goes through the FMI 2.0 C ABI.
//!
//! The scene is kept small so the whole file runs in a few seconds: l0 =
//! 1 mm (51 x 101 particles, dt = 33.9 ns; exitInit logs advice about the
//! particles per wavelength and returns fmi2OK), stop times of 5-20 us.
//! Probe A is moved from the bottom face up to x3 = 90 mm, 10 mm below the
//! driven top face, so the wave reaches it after ~3.3 us (C33 wave speed
//! 3072 m/s).
//!
//! The tests by FMI call group: `lifecycle` (instantiation, call sequence,
//! reset, independent instances), `values` (getters, setters, parameters),
//! `states` (saved and serialized FMU states), `cosim` (fmi2DoStep, the
//! direct drive, fmi2GetRealStatus).

#[path = "../fmu_common/mod.rs"]
mod fmu_common;

mod cosim;
mod lifecycle;
mod states;
mod values;

use fmu_common::*;

/// The drive amplitude's start value [m] (modelDescription).
const A: f64 = 1e-8;
/// The burst frequency's start value [Hz].
const F: f64 = 1e6;

fn assert_finite(o: &Outputs, t: f64) {
    for (j, x) in o.iter().enumerate() {
        assert!(x.is_finite(), "{} = {x} at t = {t:e}", OUTPUT_NAMES[j]);
    }
}

/// Asserts `status` is fmi2Error and the log has the layer's
/// "fmi2Xxx: illegal call sequence" error; clears the log.
#[track_caller]
fn assert_illegal(inst: &Inst, status: fmi2Status, func: &str) {
    assert_eq!(status, fmi2Error, "{func} returned {status}");
    let needle = format!("{func}: illegal call sequence");
    assert!(
        inst.logged_error(&[&needle]),
        "{needle} not logged: {:?}",
        inst.records()
    );
    inst.clear_log();
}

/// Asserts `status` is fmi2Error and one logged error holds every needle;
/// clears the log.
#[track_caller]
fn assert_error_logged(inst: &Inst, status: fmi2Status, needles: &[&str]) {
    assert_eq!(status, fmi2Error, "expected fmi2Error for {needles:?}");
    assert!(
        inst.logged_error(needles),
        "no logged error with {needles:?}: {:?}",
        inst.records()
    );
    inst.clear_log();
}

/// One instance alone: the setup, the drive amplitude, `n` steps of `h`.
fn solo(setup: &Setup, amplitude: f64, h: f64, n: usize) -> Vec<(f64, Outputs)> {
    let inst = instantiate("solo");
    inst.init(setup);
    assert_eq!(inst.set_reals(&[vr::DRIVE_AMPLITUDE], &[amplitude]), fmi2OK);
    inst.run(0.0, h, n)
}
