//! Plane waves of eq. (6) against exact references.
//!
//! Goal: the solver propagates plane waves at the analytic speeds, with the
//! dispersion the MPS stencil predicts.
//! Setup (`mpscrack::engine::verify`, shared with `fmu report`): a doubly
//! periodic strip (6 particles across, one wavelength of
//! `ppw` particles along the wave), one Fourier mode as the initial field.
//! On a periodic lattice a Fourier mode is an exact discrete eigenmode, so
//! the recorded displacement obeys u_{n+1} + u_{n-1} = 2 cos(theta) u_n and
//! theta gives the measured frequency exactly.
//! Reference: (a) the analytic speeds sqrt(C33/rho) = 3072.1 m/s,
//! sqrt(C11/rho) = 8856.5 m/s and, for eq. (6)'s shear wave,
//! sqrt(2 C55/rho) = 2850.4 m/s; (b) the stencil's dispersion relation,
//! written out below independently of the solver from the lattice sums of
//! eq. (1)-(3).
//! Tolerance: the solver must match (b) to 1e-9 (round-off; it is the same
//! operator), and (a) within the dispersion (b) predicts plus 1e-9. The
//! measured errors against (a) are printed and bounded: at 10 and 20
//! particles per wavelength, P along x3: -2.49 % and -0.63 %; P along x1:
//! -6.44 % and -1.65 %; eq. (6) shear along x3: -1.78 % and -0.45 %.

use mpscrack::engine::kernel::{lattice_offsets, weight};
use mpscrack::engine::verify::{self, Wave};
use mpscrack::engine::Scene;
use std::f64::consts::PI;

/// Measured (spatial) phase speed omega / k and fully discrete phase speed
/// theta / (k dt) of one mode, on the strip of `verify::strip` at
/// l0 = 1 mm (`verify::measure`).
fn measure(wave: Wave, ppw: usize, courant: f64) -> (f64, f64) {
    let mut base = Scene::paper();
    base.solver.courant = courant;
    let scene = verify::strip(&base, wave, ppw, 1e-3);
    let m = verify::measure(&scene, wave, ppw).unwrap();
    (m.spatial, m.full)
}

/// Dispersion of eq. (6) on the lattice, from the operator sums: for a
/// mode exp(i k x) along `axis`, the gradient and divergence symbols are
/// i g(k), g = d/n0 sum w x sin(k x) / r^2, and the Laplacian symbol is
/// -L(k), L = 2d/n0 sum w (1 - cos(k x)) / r^2 (l0 = 1 lattice units).
fn predicted_speed(wave: Wave, ppw: usize, l0: f64) -> f64 {
    let m = Scene::paper().material;
    let re = 2.1;
    let offs = lattice_offsets(re);
    let w = |o: &(i32, i32)| weight(((o.0 * o.0 + o.1 * o.1) as f64).sqrt(), re);
    let n0: f64 = offs.iter().map(w).sum();
    let k = 2.0 * PI / ppw as f64;
    let comp = |o: &(i32, i32)| match wave {
        Wave::P1 => o.0 as f64,
        _ => o.1 as f64,
    };
    let r2 = |o: &(i32, i32)| (o.0 * o.0 + o.1 * o.1) as f64;
    let g: f64 = 2.0 / n0
        * offs
            .iter()
            .map(|o| w(o) * comp(o) * (k * comp(o)).sin() / r2(o))
            .sum::<f64>();
    let lap: f64 = 4.0 / n0
        * offs
            .iter()
            .map(|o| w(o) * (1.0 - (k * comp(o)).cos()) / r2(o))
            .sum::<f64>();
    let g55 = 2.0 * m.C55 / m.density;
    let omega2 = match wave {
        Wave::P3 => (m.C33 - 2.0 * m.C55) / m.density * g * g + g55 * lap,
        Wave::P1 => (m.C11 - 2.0 * m.C55) / m.density * g * g + g55 * lap,
        Wave::S3 => g55 * lap,
    };
    omega2.sqrt() / k * l0 / l0
}

/// The analytic speed of eq. (6) (formulation 1): its shear wave runs at
/// sqrt(2 C55 / rho).
fn exact_speed(wave: Wave) -> f64 {
    verify::continuum_speed(&Scene::paper(), wave)
}

#[test]
fn analytic_speeds_are_the_papers() {
    assert!((exact_speed(Wave::P3) - 3072.1).abs() < 0.05);
    assert!((exact_speed(Wave::P1) - 8856.5).abs() < 0.05);
    // Eq. (6) carries shear at sqrt(2 C55 / rho), not sqrt(C55 / rho) = 2015.6.
    assert!((exact_speed(Wave::S3) - 2850.4).abs() < 0.05);
}

#[test]
fn plane_waves_travel_at_the_analytic_speeds_with_the_predicted_dispersion() {
    for wave in [Wave::P3, Wave::P1, Wave::S3] {
        for (ppw, bound) in [(10usize, 0.07), (20, 0.017), (40, 0.0042)] {
            let (c_space, c_full) = measure(wave, ppw, 0.3);
            let c_pred = predicted_speed(wave, ppw, 1e-3);
            let c_exact = exact_speed(wave);
            let err = c_space / c_exact - 1.0;
            println!(
                "{wave:?} {ppw:>2} ppw: spatial {c_space:.2} m/s ({:+.3} %), with time stepping {c_full:.2} m/s ({:+.3} %), exact {c_exact:.2}",
                100.0 * err,
                100.0 * (c_full / c_exact - 1.0)
            );
            assert!(
                (c_space / c_pred - 1.0).abs() < 1e-9,
                "{wave:?} {ppw}: {c_space} vs predicted {c_pred}"
            );
            assert!(
                err < 0.0 && err.abs() < bound,
                "{wave:?} {ppw}: error {err}"
            );
            // Leapfrog's phase lead partly offsets the stencil's lag.
            assert!(c_full > c_space);
        }
    }
}

#[test]
fn dispersion_error_converges_at_second_order() {
    // Goal: the stencil is second-order accurate. Reference: the exact
    // speed. Tolerance: observed order within 0.1 of 2.
    for wave in [Wave::P3, Wave::P1, Wave::S3] {
        let e20 = 1.0 - measure(wave, 20, 0.3).0 / exact_speed(wave);
        let e40 = 1.0 - measure(wave, 40, 0.3).0 / exact_speed(wave);
        let order = (e20 / e40).log2();
        assert!((order - 2.0).abs() < 0.1, "{wave:?}: order {order}");
    }
}
