//! Formulation 2 in the current configuration (src/engine/hyper.rs): the
//! discrete strain energy of formulation 2 with Green-Lagrange strains.
//! Its force is the exact gradient of that energy, it is invariant under
//! finite rigid rotations, and it reduces to formulation 2 (linearised) at
//! small amplitude.

mod engine_common;

use engine_common::{free_plate, noise, sweep_against_reference};
use mpscrack::engine::scene::{Formulation, GeometricForm, Probe};
use mpscrack::engine::{Scene, Simulation};

/// A free plate (no drive) of nx x nz particles at l0 = 1 mm with the
/// paper's material, formulation 2, current configuration; the crack
/// (6 mm, horizontal, through the centre) optional, contact off.
fn plate(nx: usize, nz: usize, crack: bool) -> Scene {
    let mut s = free_plate(nx, nz, crack);
    s.solver.geometry = GeometricForm::Current;
    s.solver.threads = 1;
    s.crack.penalty = 0.0;
    s
}

/// The elastic acceleration and strain energy of a displacement field.
fn state(sim: &mut Simulation, u1: &[f64], u3: &[f64]) -> (Vec<f64>, Vec<f64>, f64) {
    let z = vec![0.0; u1.len()];
    sim.set_fields(u1, u3, &z, &z);
    let (a1, a3) = sim.acceleration();
    (a1, a3, sim.energy().strain)
}

/// A large smooth deformation (strains up to ~8 %, a finite rotation of
/// 0.2 rad) plus particle noise of 0.02 l0: far outside the linear range.
fn large_field(sim: &Simulation, seed: u64) -> (Vec<f64>, Vec<f64>) {
    let p = sim.lattice().positions();
    let l0 = sim.lattice().l0;
    let mut rnd = noise(seed);
    let (c, s) = (0.2f64.cos(), 0.2f64.sin());
    let (mut u1, mut u3) = (Vec::new(), Vec::new());
    for q in &p {
        let (x, z) = (q[0] / 0.01, q[1] / 0.01);
        // F = R (I + G): G a smooth strain-like field.
        let g1 = 0.06 * x * z - 0.03 * z * z + 0.04 * x;
        let g3 = 0.05 * x * x + 0.08 * z - 0.02 * x * z;
        let y = [q[0] + 0.01 * g1, q[1] + 0.01 * g3];
        let r = [c * y[0] - s * y[1], s * y[0] + c * y[1]];
        u1.push(r[0] - q[0] + 0.02 * l0 * rnd());
        u3.push(r[1] - q[1] + 0.02 * l0 * rnd());
    }
    (u1, u3)
}

/// Goal: the force is minus the exact gradient of the energy the
/// diagnostic reports. Setup: free 13 x 11 plates at l0 = 1 mm, with and
/// without the crack (cut interactions, contact off), a large deformation
/// (strains up to ~8 %, rotated by 0.2 rad, particle noise). Reference: the
/// central finite difference of `Simulation::energy().strain` in every
/// degree of freedom, step 1e-7 l0. Tolerance: 1e-6 of the largest force
/// (the difference's truncation and round-off; measured ~1e-9); the
/// linearised formulation's force differs from it by far more (> 5 %),
/// so the check sees the nonlinear terms.
#[test]
fn the_force_is_the_gradient_of_the_green_lagrange_energy() {
    for crack in [false, true] {
        let s = plate(13, 11, crack);
        let mut sim = Simulation::new(&s, 0.0).unwrap();
        let mut ls = s.clone();
        ls.solver.geometry = GeometricForm::Linearised;
        let mut lin = Simulation::new(&ls, 0.0).unwrap();
        let m = s.material.density * s.mesh.spacing * s.mesh.spacing;
        let (u1, u3) = large_field(&sim, 7);
        let (a1, a3, _) = state(&mut sim, &u1, &u3);
        let (b1, b3, _) = state(&mut lin, &u1, &u3);
        let scale = a1.iter().chain(&a3).fold(0.0f64, |a, b| a.max(b.abs()));
        let h = 1e-7 * s.mesh.spacing;
        let (mut worst, mut lin_off) = (0.0f64, 0.0f64);
        for comp in 0..2 {
            for k in 0..u1.len() {
                let mut v = [u1.clone(), u3.clone()];
                v[comp][k] += h;
                let wp = state(&mut sim, &v[0], &v[1]).2;
                v[comp][k] -= 2.0 * h;
                let wm = state(&mut sim, &v[0], &v[1]).2;
                let fd = -(wp - wm) / (2.0 * h) / m;
                let (a, b) = if comp == 0 {
                    (a1[k], b1[k])
                } else {
                    (a3[k], b3[k])
                };
                worst = worst.max((a - fd).abs() / scale);
                lin_off = lin_off.max((b - fd).abs() / scale);
            }
        }
        println!(
            "crack {crack}: |a + dW/du / m| <= {worst:.2e} of the largest |a| ({scale:.3e} m/s^2); the linearised force differs by {lin_off:.2e}"
        );
        assert!(worst < 1e-6, "{worst}");
        assert!(lin_off > 5e-2, "{lin_off}");
    }
}

/// Goal: exact invariance under finite rigid rotations. Setup: free
/// 13 x 11 plates with and without the crack (with contact: penalty 0.1),
/// u = (R - I) X + t for rotations of 0.3 and 1.5 rad. Reference: zero
/// force and zero strain energy (F = R, E = 0 exactly; every bond keeps
/// its length). Tolerance: 1e-10 of the force a strain of 1e-3 gives, i.e.
/// the force of a strain of 1e-13 (round-off of the bond and gradient sums
/// on displacements of a few l0; measured 3.1e-12); the linearised formulation's force on the same field is
/// of the order of that of a strain of (1 - cos 0.3) = 4.5 %.
#[test]
fn a_finite_rigid_rotation_gives_zero_force() {
    for crack in [false, true] {
        let mut s = plate(13, 11, crack);
        s.crack.penalty = 0.1;
        let mut sim = Simulation::new(&s, 0.0).unwrap();
        let p = sim.lattice().positions();
        // The force scale: a uniform strain 1e-3 along x1 (free plate:
        // the surface particles carry its traction).
        let e1: Vec<f64> = p.iter().map(|q| 1e-3 * q[0]).collect();
        let z = vec![0.0; p.len()];
        let (s1, s3, _) = state(&mut sim, &e1, &z);
        let scale = s1.iter().chain(&s3).fold(0.0f64, |a, b| a.max(b.abs()));
        for angle in [0.3f64, 1.5] {
            let (c, sn) = (angle.cos(), angle.sin());
            let u1: Vec<f64> = p
                .iter()
                .map(|q| c * q[0] - sn * q[1] - q[0] + 2e-3)
                .collect();
            let u3: Vec<f64> = p
                .iter()
                .map(|q| sn * q[0] + c * q[1] - q[1] - 1e-3)
                .collect();
            let (a1, a3, w) = state(&mut sim, &u1, &u3);
            let amax = a1.iter().chain(&a3).fold(0.0f64, |a, b| a.max(b.abs()));
            let e = sim.energy();
            println!(
                "crack {crack}, rotation {angle} rad: max |a| {:.2e} of the strain-1e-3 force, strain energy {w:.2e}, contact {:.2e} J/m",
                amax / scale,
                e.contact
            );
            assert!(amax < 1e-10 * scale, "{amax} vs {scale}");
            assert!(
                w.abs() < 1e-20 && e.contact.abs() < 1e-20,
                "{w} {}",
                e.contact
            );
        }
        // The linearised form sees a strain.
        let mut ls = s.clone();
        ls.solver.geometry = GeometricForm::Linearised;
        let mut lin = Simulation::new(&ls, 0.0).unwrap();
        let (c, sn) = (0.3f64.cos(), 0.3f64.sin());
        let u1: Vec<f64> = p.iter().map(|q| c * q[0] - sn * q[1] - q[0]).collect();
        let u3: Vec<f64> = p.iter().map(|q| sn * q[0] + c * q[1] - q[1]).collect();
        let (a1, a3, _) = state(&mut lin, &u1, &u3);
        let amax = a1.iter().chain(&a3).fold(0.0f64, |a, b| a.max(b.abs()));
        assert!(amax > 10.0 * scale, "{amax} vs {scale}");
    }
}

/// Relative L2 difference of probe A's u3 between formulation 2 in the
/// current configuration and linearised, the paper's scene at l0 = 1 mm
/// without the crack, 30 us.
fn form_difference(amplitude: f64) -> f64 {
    let mut lin = Scene::paper();
    lin.mesh.spacing = 1e-3;
    lin.crack.enabled = false;
    lin.solver.formulation = Formulation::Exact;
    lin.solver.threads = 1;
    lin.drive.amplitude = amplitude;
    engine_common::form_difference(&lin, 30e-6)
}

/// Goal: at small amplitude formulation 2 in the current configuration is
/// formulation 2 linearised, the difference being the geometric
/// nonlinearity (proportional to the amplitude). Setup: the paper's scene
/// at l0 = 1 mm without the crack, 30 us, probe A, drive 100 nm and
/// 10 nm. Reference: the linearised run. Tolerance: the difference is
/// small (< 1e-3 at 100 nm, strain ~1e-4; measured 4.49e-4) and 10 times
/// smaller at 10 nm to 1 % (measured 4.49e-5).
#[test]
fn the_current_form_reduces_to_the_linearised_in_proportion_to_the_amplitude() {
    let d100 = form_difference(100e-9);
    let d10 = form_difference(10e-9);
    println!(
        "formulation 2, current vs linearised, probe A u3, relative L2: {d100:.3e} at 100 nm, {d10:.3e} at 10 nm"
    );
    assert!(d100 > 0.0 && d100 < 1e-3, "{d100}");
    assert!((d100 / d10 / 10.0 - 1.0).abs() < 0.01, "{d100} {d10}");
}

/// The 12 mm box of tests/hard_cases/ (`box_quarter_mm`, l0 = 0.25 mm)
/// without the crack, formulation 2, current configuration.
fn box_without_crack(amplitude: f64, courant: f64) -> Scene {
    let mut s = Scene::paper();
    s.geometry.width = 0.012;
    s.geometry.height = 0.012;
    s.mesh.spacing = 0.25e-3;
    s.crack.enabled = false;
    s.drive.x1 = 0.006;
    s.drive.width = 0.008;
    s.probe = Probe {
        x1: 0.006,
        x3: 0.0,
        ..Probe::default()
    };
    s.probe2 = Probe {
        x1: 0.006,
        x3: 0.006,
        ..Probe::default()
    };
    s.solver.threads = 1;
    s.solver.formulation = Formulation::Exact;
    s.solver.geometry = GeometricForm::Current;
    s.solver.courant = courant;
    s.drive.amplitude = amplitude;
    s
}

/// Largest |E / E0 - 1| of the leapfrog energy and of the modified energy
/// (leapfrog plus [`verify::modified_energy_term`]) every microsecond after the
/// burst to `stop`.
fn drifts(s: &Scene, stop: f64) -> (f64, f64) {
    let mut sim = Simulation::new(s, 0.0).unwrap();
    let quiet = (s.drive.cycles + 1.0) / s.drive.frequency;
    let (mut e0, mut c0) = (f64::NAN, f64::NAN);
    let (mut de, mut dc) = (0.0f64, 0.0f64);
    for k in 1..=(stop / 1e-6).round() as usize {
        let t = k as f64 * 1e-6;
        sim.advance_to(t, |_| {}).unwrap();
        if t >= quiet {
            let e = sim.energy().total();
            let c = e + mpscrack::engine::verify::modified_energy_term(&sim);
            if e0.is_nan() {
                (e0, c0) = (e, c);
            }
            de = de.max((e / e0 - 1.0).abs());
            dc = dc.max((c / c0 - 1.0).abs());
        }
    }
    (de, dc)
}

/// Goal: symplectic Euler on the conservative nonlinear force conserves a
/// modified energy: no drift at large drive. Setup: the 12 mm box at
/// l0 = 0.25 mm without the crack, 10 um drive (strains ~2 %), 30 us
/// after the burst, at Courant 0.3 and 0.15. Reference: backward error
/// analysis: the scheme conserves H~ = H + dt^2 (v . W'' v / 12 -
/// |grad W|^2 / 24) + O(dt^4) (v synchronous), which exceeds the leapfrog
/// energy E_k = 1/2 m v_{k-1/2} . v_{k+1/2} + W by dt^2 / 12 (v . W'' v +
/// |grad W|^2) (exactly conserved for a quadratic W). Tolerance, from the
/// measurement: the corrected energy constant to 1e-6 (measured 1.3e-7 at
/// Courant 0.3, 7.6e-9 at 0.15: O(dt^4)); E_k itself moves by up to 3e-4
/// (measured 9.6e-5) and by 4 times less at half the step (dt^2, within
/// 20 %; measured 4.07): the
/// O(dt^2) term grows as the nonlinearity moves energy to higher
/// frequencies; formulation 1's current form gains +3.1e-2 here
/// (tests/hard_cases/).
#[test]
fn the_modified_energy_is_conserved_at_large_drive() {
    let (e1, c1) = drifts(&box_without_crack(10e-6, 0.3), 30e-6);
    let (e2, c2) = drifts(&box_without_crack(10e-6, 0.15), 30e-6);
    println!(
        "10 um, no crack, 30 us: leapfrog energy within {e1:.2e} (Courant 0.3), {e2:.2e} (0.15); modified energy within {c1:.2e}, {c2:.2e}"
    );
    assert!(c1 < 1e-6 && c2 < 1e-6, "{c1} {c2}");
    assert!(e1 < 3e-4, "{e1}");
    assert!((e1 / e2 / 4.0 - 1.0).abs() < 0.2, "{e1} {e2}");
}

/// Goal: the fixed-stencil sweep of formulation 2 in the current
/// configuration (regular particles, row bands over threads) is the
/// reference path. Setup: the paper's scene at l0 = 1 mm with the crack and
/// a large drive (5 um, 0.005 l0: the nonlinear terms matter; the contact
/// engages), 1,200 steps, one and two threads. Reference: the same scene
/// stepped by `step_reference` (the interaction lists of every particle).
/// Tolerance: bit-identical (the same arithmetic per particle); measured 0.
#[test]
fn the_fixed_stencil_sweep_is_the_reference() {
    for threads in [1u32, 2] {
        let mut s = Scene::paper();
        s.mesh.spacing = 1e-3;
        s.solver.formulation = Formulation::Exact;
        s.solver.geometry = GeometricForm::Current;
        s.solver.threads = threads;
        s.drive.amplitude = 5e-6;
        let (diff, scale, contact) = sweep_against_reference(&s, 1200);
        println!(
            "threads {threads}: max difference {:.2e} of max |u| ({scale:.2e} m), contact ratio reached {contact}",
            diff / scale
        );
        assert!(contact > 0.0);
        assert_eq!(diff, 0.0, "{diff} vs {scale}");
    }
}
