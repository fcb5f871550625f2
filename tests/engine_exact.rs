//! Formulation 2 (the exact orthotropic equations, src/engine/exact.rs)
//! against exact references.
//!
//! Plane waves: as in tests/engine_waves.rs, a doubly periodic lattice holds
//! one Fourier mode, an exact discrete eigenmode (with the polarization of
//! the discrete symbol), so the recurrence u_{n+1} + u_{n-1} = (2 - w^2 dt^2)
//! u_n gives the measured frequency exactly. References: (a) the Christoffel
//! speeds of the exact equations (8856.5, 3072.1, 2015.6 m/s along the axes,
//! 6468.0 / 2482.9 m/s at 45 degrees); (b) the stencil's dispersion relation,
//! written out below from the bond stiffnesses and the MPS gradient sums
//! (independently of the solver's symbol). The solver must match (b) to
//! 1e-9 (it is the same operator), and (a) within the dispersion budget:
//! |error| <= 1 % at 20 particles per wavelength for every wave (the
//! measured errors are printed; the 45-degree waves use a 28 x 28 square,
//! 28 / sqrt 2 = 19.8 particles per wavelength).

mod engine_common;

use engine_common::{
    eig, free_plate, mode_w2dt2, noise, periodic, ppw, sweep_against_reference, Wave,
};
use mpscrack::engine::exact::Split;
use mpscrack::engine::kernel::{lattice_offsets, weight};
use mpscrack::engine::scene::Formulation;
use mpscrack::engine::{Scene, Simulation};
use std::f64::consts::PI;

fn exact(mut s: Scene) -> Scene {
    s.solver.formulation = Formulation::Exact;
    s
}

const WAVES: [Wave; 6] = [Wave::P1, Wave::P3, Wave::S3, Wave::S1, Wave::P45, Wave::S45];

fn material() -> [f64; 5] {
    let m = Scene::paper().material;
    [m.density, m.C11, m.C13, m.C33, m.C55]
}

/// Christoffel speeds (qP, qSV) for propagation angle `a` to x1.
fn christoffel(a: f64) -> (f64, f64) {
    let [rho, c11, c13, c33, c55] = material();
    let (c, s) = (a.cos(), a.sin());
    let g11 = c11 * c * c + c55 * s * s;
    let g33 = c55 * c * c + c33 * s * s;
    let g13 = (c13 + c55) * c * s;
    let mid = (g11 + g33) / 2.0;
    let r = (((g11 - g33) / 2.0).powi(2) + g13 * g13).sqrt();
    (((mid + r) / rho).sqrt(), ((mid - r) / rho).sqrt())
}

fn exact_speed(w: Wave) -> f64 {
    let [rho, c11, _, c33, c55] = material();
    match w {
        Wave::P1 => (c11 / rho).sqrt(),
        Wave::P3 => (c33 / rho).sqrt(),
        Wave::S1 | Wave::S3 => (c55 / rho).sqrt(),
        Wave::P45 => christoffel(PI / 4.0).0,
        Wave::S45 => christoffel(PI / 4.0).1,
    }
}

/// The stencil's symbol D(k) (l0 = 1 lattice units, per rho times l0^2):
/// bonds kappa / rho n n^T (1 - cos k.r), remainder g g^T-weighted with the
/// MPS gradient sums g_a = 2 / n0 sum w r_a sin(k.r) / r^2.
fn symbol(k: [f64; 2]) -> [[f64; 2]; 2] {
    let [rho, c11, c13, c33, c55] = material();
    let re = 2.1;
    let sp = Split::new(c11, c13, c33, c55, re).unwrap();
    let offs = lattice_offsets(re);
    let w = |x: i32, z: i32| weight(((x * x + z * z) as f64).sqrt(), re);
    let n0: f64 = offs.iter().map(|o| w(o.0, o.1)).sum();
    let mut d = [[0.0; 2]; 2];
    let (mut g1, mut g3) = (0.0, 0.0);
    for &(x, z) in &offs {
        let (xf, zf) = (x as f64, z as f64);
        let r2 = xf * xf + zf * zf;
        let ph = k[0] * xf + k[1] * zf;
        let beta = if x != 0 && z != 0 {
            sp.beta_off
        } else if z == 0 {
            sp.beta1
        } else {
            sp.beta3
        };
        let kap = beta * w(x, z) / rho * (1.0 - ph.cos()) / r2;
        d[0][0] += kap * xf * xf;
        d[0][1] += kap * xf * zf;
        d[1][1] += kap * zf * zf;
        g1 += 2.0 / n0 * w(x, z) * xf * ph.sin() / r2;
        g3 += 2.0 / n0 * w(x, z) * zf * ph.sin() / r2;
    }
    d[0][0] += sp.cr11 / rho * g1 * g1;
    d[0][1] += sp.cr13 / rho * g1 * g3;
    d[1][1] += sp.cr33 / rho * g3 * g3;
    d[1][0] = d[0][1];
    d
}

/// Wave vector (lattice units), lattice size (nx, nz), polarization and
/// predicted spatial speed of a wave at `n` particles per period.
fn setup(w: Wave, n: usize) -> ([f64; 2], (usize, usize), [f64; 2], f64) {
    let q = 2.0 * PI / n as f64;
    let (k, dims) = match w {
        Wave::P1 | Wave::S1 => ([q, 0.0], (n, 6)),
        Wave::P3 | Wave::S3 => ([0.0, q], (6, n)),
        Wave::P45 | Wave::S45 => ([q, q], (n, n)),
    };
    let d = symbol(k);
    let [(lp, vp), (ls, vs)] = eig([d[0][0], d[0][1], d[1][1]]);
    let kk = (k[0] * k[0] + k[1] * k[1]).sqrt();
    // Which branch: qP is the larger eigenvalue for this material.
    let (l, v) = match w {
        Wave::P1 | Wave::P3 | Wave::P45 => (lp, vp),
        _ => (ls, vs),
    };
    (k, dims, v, l.sqrt() / kk)
}

/// Spatial and fully discrete phase speeds measured on the periodic
/// lattice, and the predicted spatial speed, at `n` particles per period.
fn measure(w: Wave, n: usize, courant: f64) -> (f64, f64, f64) {
    let l0 = 1e-3;
    let (k, (nx, nz), v, pred) = setup(w, n);
    let mut s = periodic(Formulation::Exact, nx, nz);
    s.solver.courant = courant;
    let mut sim = Simulation::new(&s, 0.0).unwrap();
    let w2dt2 = mode_w2dt2(&mut sim, v, |p| k[0] * p[0] / l0 + k[1] * p[1] / l0);
    let dt = sim.dt();
    let kk = (k[0] * k[0] + k[1] * k[1]).sqrt() / l0;
    let omega = w2dt2.sqrt() / dt;
    let theta = (1.0 - w2dt2 / 2.0).acos();
    (omega / kk, theta / (kk * dt), pred)
}

#[test]
fn christoffel_speeds_are_the_issues() {
    for (w, c) in [
        (Wave::P1, 8856.5),
        (Wave::P3, 3072.1),
        (Wave::S3, 2015.6),
        (Wave::P45, 6468.0),
        (Wave::S45, 2482.9),
    ] {
        assert!(
            (exact_speed(w) - c).abs() < 0.05,
            "{w:?} {}",
            exact_speed(w)
        );
    }
}

/// Dispersion budget: |spatial error| <= 1 % at 20 particles per
/// wavelength (19.8 at 45 degrees), and the measured speed is the stencil's
/// own dispersion relation to 1e-9.
#[test]
fn plane_waves_travel_at_the_christoffel_speeds_within_the_dispersion_budget() {
    for w in WAVES {
        let sizes = if matches!(w, Wave::P45 | Wave::S45) {
            [14usize, 28, 56]
        } else {
            [10, 20, 40]
        };
        for n in sizes {
            let (c_space, c_full, c_pred) = measure(w, n, 0.3);
            let c_exact = exact_speed(w);
            let err = c_space / c_exact - 1.0;
            println!(
                "{w:?} {:>5.1} ppw: spatial {c_space:.2} m/s ({:+.3} %), with time stepping {c_full:.2} m/s ({:+.3} %), exact {c_exact:.2}",
                ppw(w, n),
                100.0 * err,
                100.0 * (c_full / c_exact - 1.0)
            );
            assert!(
                (c_space / c_pred - 1.0).abs() < 1e-9,
                "{w:?} {n}: {c_space} vs predicted {c_pred}"
            );
            if (19.0..21.0).contains(&ppw(w, n)) {
                assert!(err.abs() < 0.01, "{w:?} {n}: error {err}");
            }
        }
    }
}

/// Goal: second-order accuracy. The spatial speed error at 10 (9.9), 20
/// (19.8) and 40 (39.6) particles per wavelength; observed order from the
/// pairs within 0.25 of 2 (10 vs 20) and 0.1 of 2 (20 vs 40).
#[test]
fn dispersion_error_converges_at_second_order() {
    for w in WAVES {
        let base = if matches!(w, Wave::P45 | Wave::S45) {
            14
        } else {
            10
        };
        let e: Vec<f64> = [base, 2 * base, 4 * base]
            .iter()
            .map(|&n| 1.0 - measure(w, n, 0.3).0 / exact_speed(w))
            .collect();
        let (o1, o2) = ((e[0] / e[1]).log2(), (e[1] / e[2]).log2());
        println!("{w:?}: errors {e:?}, orders {o1:.3} {o2:.3}");
        assert!((o1 - 2.0).abs() < 0.25, "{w:?}: order {o1}");
        assert!((o2 - 2.0).abs() < 0.1, "{w:?}: order {o2}");
    }
}

/// A free plate (no drive, optional crack) at l0 = 1 mm, formulation 2.
fn plate(nx: usize, nz: usize, crack: bool) -> Scene {
    free_plate(nx, nz, crack)
}

/// The elastic acceleration of a displacement field (no contact engaged:
/// penalty 0).
fn accel(sim: &mut Simulation, u1: &[f64], u3: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let z = vec![0.0; u1.len()];
    sim.set_fields(u1, u3, &z, &z);
    sim.acceleration()
}

/// Goal: the operator is exact on polynomials. Setup: a free 21 x 21 plate;
/// quadratic fields. Reference: the exact equations' right-hand side
/// (C11 u1,11 + C55 u1,33 + (C13 + C55) u3,13, ...) / rho at every particle
/// at least 4 l0 from the surfaces (the two-pass reach); a rigid rotation
/// gives zero acceleration everywhere, surfaces and crack faces included;
/// a linear field zero in the interior. Tolerance: 1e-9 of the scale.
#[test]
fn the_operator_is_exact_on_quadratic_fields_and_rigid_motions() {
    let [rho, c11, c13, c33, c55] = material();
    let mut sim = Simulation::new(&plate(21, 21, false), 0.0).unwrap();
    let lat = sim.lattice().clone();
    let p = lat.positions();
    // u1 = a x^2 + b x z + c z^2, u3 = d x^2 + e x z + f z^2 (1/m)
    let (a, b, c, d, e, f) = (1.0, -2.0, 0.5, 0.7, 1.3, -0.4);
    let u1: Vec<f64> = p
        .iter()
        .map(|q| 1e-3 * (a * q[0] * q[0] + b * q[0] * q[1] + c * q[1] * q[1]) + 1e-9)
        .collect();
    let u3: Vec<f64> = p
        .iter()
        .map(|q| 1e-3 * (d * q[0] * q[0] + e * q[0] * q[1] + f * q[1] * q[1]))
        .collect();
    let (a1, a3) = accel(&mut sim, &u1, &u3);
    let ex1 = 1e-3 * (c11 * 2.0 * a + c55 * 2.0 * c + (c13 + c55) * e) / rho;
    let ex3 = 1e-3 * (c55 * 2.0 * d + c33 * 2.0 * f + (c13 + c55) * b) / rho;
    let scale = ex1.abs().max(ex3.abs());
    let mut checked = 0;
    for i in 0..lat.len() {
        let (ix, iz) = (i % lat.nx, i / lat.nx);
        if ix >= 4 && iz >= 4 && ix + 4 < lat.nx && iz + 4 < lat.nz {
            assert!(
                (a1[i] - ex1).abs() < 1e-9 * scale,
                "{i}: {} vs {ex1}",
                a1[i]
            );
            assert!(
                (a3[i] - ex3).abs() < 1e-9 * scale,
                "{i}: {} vs {ex3}",
                a3[i]
            );
            checked += 1;
        }
    }
    assert_eq!(checked, 13 * 13);
    // Linear: zero in the interior.
    let u1: Vec<f64> = p.iter().map(|q| 2e-6 * q[0] - 1e-6 * q[1]).collect();
    let u3: Vec<f64> = p.iter().map(|q| 3e-6 * q[0] + 5e-7 * q[1]).collect();
    let (a1, a3) = accel(&mut sim, &u1, &u3);
    let typical = c11 / rho * 1e-6 / 1e-3;
    for i in 0..lat.len() {
        let (ix, iz) = (i % lat.nx, i / lat.nx);
        if ix >= 4 && iz >= 4 && ix + 4 < lat.nx && iz + 4 < lat.nz {
            assert!(a1[i].abs() < 1e-9 * typical && a3[i].abs() < 1e-9 * typical);
        }
    }
    // Rigid rotation (and translation): zero everywhere, with the crack too.
    for crack in [false, true] {
        let mut s = plate(21, 21, crack);
        s.crack.penalty = 0.0;
        let mut sim = Simulation::new(&s, 0.0).unwrap();
        let u1: Vec<f64> = p.iter().map(|q| -1e-6 * q[1] + 1e-9).collect();
        let u3: Vec<f64> = p.iter().map(|q| 1e-6 * q[0] - 2e-9).collect();
        let (a1, a3) = accel(&mut sim, &u1, &u3);
        let worst = a1.iter().chain(&a3).fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(worst < 1e-9 * typical, "crack {crack}: {worst}");
    }
}

/// Goal: the discrete force is minus the gradient of a quadratic energy:
/// the stiffness is symmetric, the total force and torque vanish, with free
/// surfaces and the crack (penalty 0). Reference: x . K y = y . K x,
/// sum f = 0, sum x cross f = 0. Tolerance: 1e-12 of |x| |K y|.
#[test]
fn the_stiffness_is_symmetric_and_conserves_momentum_with_surfaces_and_crack() {
    let mut s = plate(25, 19, true);
    s.crack.penalty = 0.0;
    let mut sim = Simulation::new(&s, 0.0).unwrap();
    let n = sim.particles();
    let p = sim.lattice().positions();
    let mut r = noise(7);
    let x: Vec<f64> = (0..2 * n).map(|_| r()).collect();
    let y: Vec<f64> = (0..2 * n).map(|_| r()).collect();
    let (ax1, ax3) = accel(&mut sim, &x[..n], &x[n..]);
    let (ay1, ay3) = accel(&mut sim, &y[..n], &y[n..]);
    let dot = |u: &[f64], a1: &[f64], a3: &[f64]| {
        (0..n).map(|i| u[i] * a1[i] + u[n + i] * a3[i]).sum::<f64>()
    };
    let (xy, yx) = (dot(&x, &ay1, &ay3), dot(&y, &ax1, &ax3));
    let norm = (0..n).map(|i| ay1[i].abs() + ay3[i].abs()).sum::<f64>();
    assert!((xy - yx).abs() < 1e-12 * norm, "{xy} vs {yx}");
    // Positive: x . (-a) > 0 for a random field.
    assert!(xy < 0.0 && yx < 0.0);
    let f1: f64 = ax1.iter().sum();
    let f3: f64 = ax3.iter().sum();
    let torque: f64 = (0..n).map(|i| p[i][0] * ax3[i] - p[i][1] * ax1[i]).sum();
    let scale = norm;
    assert!(
        f1.abs() < 1e-12 * scale && f3.abs() < 1e-12 * scale,
        "{f1} {f3}"
    );
    assert!(torque.abs() < 1e-12 * scale * 0.024, "{torque}");
}

/// Goal: no zero-energy mode but the rigid motions. Setup: a doubly periodic
/// 8 x 8 lattice; the checkerboard modes k = (pi, 0), (0, pi), (pi, pi)
/// with either polarization, the zero modes of a plain two-pass stress
/// divergence. Reference: each is an eigenmode, a = -lambda u, with lambda
/// the symbol's eigenvalue. Tolerance: lambda >= 5 % of the operator's
/// largest eigenvalue (the stability limit), round-off on the eigenmode.
#[test]
fn checkerboard_modes_carry_energy() {
    let l0 = 1e-3;
    let s = periodic(Formulation::Exact, 8, 8);
    let mut sim = Simulation::new(&s, 0.0).unwrap();
    let lam_max = (2.0 / sim.stability_limit()).powi(2);
    let lat = sim.lattice().clone();
    for k in [[PI, 0.0], [0.0, PI], [PI, PI]] {
        for pol in [[1.0, 0.0], [0.0, 1.0]] {
            let f: Vec<f64> = lat
                .positions()
                .iter()
                .map(|q| 1e-9 * (k[0] * q[0] / l0 + k[1] * q[1] / l0).cos())
                .collect();
            let u1: Vec<f64> = f.iter().map(|v| v * pol[0]).collect();
            let u3: Vec<f64> = f.iter().map(|v| v * pol[1]).collect();
            let (a1, a3) = accel(&mut sim, &u1, &u3);
            let lam = -(0..lat.len())
                .map(|i| a1[i] * u1[i] + a3[i] * u3[i])
                .sum::<f64>()
                / f.iter().map(|v| v * v).sum::<f64>();
            let d = symbol(k);
            let expect = if pol[0] == 1.0 { d[0][0] } else { d[1][1] } / (l0 * l0);
            println!(
                "k = {k:?}, polarization {pol:?}: lambda / lambda_max = {:.4}",
                lam / lam_max
            );
            assert!((lam / expect - 1.0).abs() < 1e-9, "{lam} vs {expect}");
            assert!(lam > 0.05 * lam_max, "{k:?} {pol:?}: {lam} vs {lam_max}");
            for i in 0..lat.len() {
                assert!((a1[i] + lam * u1[i]).abs() < 1e-9 * lam * 1e-9);
                assert!((a3[i] + lam * u3[i]).abs() < 1e-9 * lam * 1e-9);
            }
        }
    }
}

/// Energy of a run at the given steps.
fn energies_at(sim: &mut Simulation, steps: &[u64]) -> Vec<f64> {
    steps
        .iter()
        .map(|&k| {
            while sim.steps() < k {
                sim.step();
            }
            sim.energy().total()
        })
        .collect()
}

/// A smooth pulse (u3 Gaussian, radius 3 l0) at the plate centre.
fn pulse(sim: &mut Simulation, centre: [f64; 2]) {
    let n = sim.particles();
    let p = sim.lattice().positions();
    let l0 = sim.lattice().l0;
    let g: Vec<f64> = p
        .iter()
        .map(|q| {
            let r2 = (q[0] - centre[0]).powi(2) + (q[1] - centre[1]).powi(2);
            1e-9 * (-r2 / (9.0 * l0 * l0)).exp()
        })
        .collect();
    let z = vec![0.0; n];
    sim.set_fields(&z, &g, &z, &z);
}

/// Goal: energy conservation with free surfaces and with free crack faces.
/// Setup: a 41 x 31 free plate, a pulse that reaches every surface (and the
/// 6 mm crack, penalty 0 so the faces move freely) and reflects, 3,000
/// steps at Courant 0.3 and 0.9 of the stability limit. Reference: the
/// leapfrog energy at step 1, exactly conserved for a linear system with a
/// symmetric stiffness. Tolerance: 1e-10 relative.
#[test]
fn energy_is_conserved_with_free_surfaces_and_free_crack_faces() {
    for crack in [false, true] {
        for frac in [None, Some(0.9)] {
            let mut s = plate(41, 31, crack);
            s.crack.penalty = 0.0;
            if let Some(f) = frac {
                let probe = Simulation::new(&s, 0.0).unwrap();
                s.solver.courant *= f * probe.stability_limit() / probe.dt();
            }
            let mut sim = Simulation::new(&s, 0.0).unwrap();
            pulse(&mut sim, [0.012, 0.02]);
            let e = energies_at(&mut sim, &[1, 500, 1000, 2000, 3000]);
            let drift = e.iter().fold(0.0f64, |m, w| m.max((w / e[0] - 1.0).abs()));
            println!(
                "crack {crack}, courant {:.3}: energy drift {drift:.2e} over 3000 steps",
                s.solver.courant
            );
            assert!(e[0] > 0.0 && drift < 1e-10, "{e:?}");
        }
    }
}

/// Goal: with contact (eq. 9) the energy stays bounded. Setup: the paper's
/// scene at l0 = 1 mm with formulation 2 (the crack claps), to 90 us.
/// Reference: the energy after the burst. Tolerance: 1e-3 (as for
/// formulation 1 in tests/engine_physics.rs).
#[test]
fn contact_keeps_the_energy_bounded_with_formulation_2() {
    let mut s = exact(Scene::paper());
    s.mesh.spacing = 1e-3;
    let mut sim = Simulation::new(&s, 0.0).unwrap();
    let mut e = Vec::new();
    let mut contact = 0.0f64;
    for k in 1..=18 {
        sim.advance_to(k as f64 * 5e-6 + 1e-6, |_| {}).unwrap();
        e.push(sim.energy().total());
        contact = contact.max(sim.outputs().contact_ratio);
    }
    let drift = e.iter().fold(0.0f64, |m, w| m.max((w / e[0] - 1.0).abs()));
    println!(
        "paper scene 1 mm, formulation 2: energy within {drift:.2e}, max contact ratio {contact}"
    );
    assert!(contact > 0.0);
    assert!(drift < 1e-3, "{e:?}");
}

/// Goal: no growing mode from random initial noise (displacement and
/// velocity at every particle). Setup: a free plate with the crack and its
/// contact, Courant 0.95 of the stability limit, 20,000 steps.
/// Reference: the initial energy; a zero-energy mode would let the
/// displacement grow linearly under a random velocity, an unstable one
/// exponentially. Tolerance: the largest displacement stays within 5 times
/// its initial value (measured 2.7) and the energy within 1 % (contact switching; measured 9.2e-6) of the
/// initial one; a periodic lattice without contact conserves it to 1e-9.
#[test]
fn random_noise_does_not_grow() {
    for periodic in [false, true] {
        let mut s = plate(33, 33, !periodic);
        if periodic {
            s.geometry.periodic_x1 = true;
            s.geometry.periodic_x3 = true;
            s.geometry.width = 32e-3;
            s.geometry.height = 32e-3;
        }
        let probe = Simulation::new(&s, 0.0).unwrap();
        s.solver.courant *= 0.95 * probe.stability_limit() / probe.dt();
        let mut sim = Simulation::new(&s, 0.0).unwrap();
        let n = sim.particles();
        let mut r = noise(11);
        let amp = 1e-9;
        let mut f = |_| amp * r();
        let (mut u1, mut u3): (Vec<f64>, Vec<f64>) =
            ((0..n).map(&mut f).collect(), (0..n).map(&mut f).collect());
        let vscale = amp / sim.dt() * 0.1;
        let (mut v1, mut v3): (Vec<f64>, Vec<f64>) = (
            (0..n).map(|_| vscale * r()).collect(),
            (0..n).map(|_| vscale * r()).collect(),
        );
        // Remove the rigid motions (a rigid drift is not a growing mode):
        // the mean translation, then the rotation about the centroid.
        for w in [&mut u1, &mut u3, &mut v1, &mut v3] {
            let mean = w.iter().sum::<f64>() / n as f64;
            w.iter_mut().for_each(|x| *x -= mean);
        }
        let p = sim.lattice().positions();
        let c = [
            p.iter().map(|q| q[0]).sum::<f64>() / n as f64,
            p.iter().map(|q| q[1]).sum::<f64>() / n as f64,
        ];
        let arm: Vec<[f64; 2]> = p.iter().map(|q| [q[0] - c[0], q[1] - c[1]]).collect();
        let r2: f64 = arm.iter().map(|a| a[0] * a[0] + a[1] * a[1]).sum();
        for (w1, w3) in [(&mut u1, &mut u3), (&mut v1, &mut v3)] {
            let th = (0..n)
                .map(|i| arm[i][0] * w3[i] - arm[i][1] * w1[i])
                .sum::<f64>()
                / r2;
            if !periodic {
                for i in 0..n {
                    w1[i] += th * arm[i][1];
                    w3[i] -= th * arm[i][0];
                }
            }
        }
        sim.set_fields(&u1, &u3, &v1, &v3);
        let e0 = sim.energy().total();
        let u0 = amp / 2.0;
        let mut worst = 0.0f64;
        let mut edev = 0.0f64;
        for block in 0..20 {
            for _ in 0..1000 {
                sim.step();
            }
            let (a, b) = sim.displacements();
            let m = a.iter().chain(b.iter()).fold(0.0f64, |m, x| m.max(x.abs()));
            worst = worst.max(m);
            let e = sim.energy().total();
            edev = edev.max((e / e0 - 1.0).abs());
            assert!(
                m < 5.0 * u0,
                "periodic {periodic}, block {block}: max |u| {m:e}"
            );
        }
        println!(
            "noise, periodic {periodic}: max |u| {:.2} x initial, energy deviation {edev:.2e}",
            worst / u0
        );
        if periodic {
            assert!(edev < 1e-9, "{edev}");
        } else {
            assert!(edev < 1e-2, "{edev}");
        }
    }
}

/// Goal: the stability limit of formulation 2 is measured right.
/// Setup: the paper's scene at l0 = 1 mm with the crack, 4,000 steps at
/// 0.99 and 1.03 of the measured limit. Reference: bounded below the limit,
/// the blow-up check reporting above it.
#[test]
fn the_stability_limit_is_real_for_formulation_2() {
    let mut s = exact(Scene::paper());
    s.mesh.spacing = 1e-3;
    s.crack.penalty = 0.0;
    let sim = Simulation::new(&s, 0.0).unwrap();
    let limit_courant = s.solver.courant * sim.stability_limit() / sim.dt();
    println!("formulation 2 elastic stability limit: Courant {limit_courant:.4}");
    for (f, stable) in [(0.99, true), (1.03, false)] {
        let mut t = s.clone();
        t.solver.courant = f * limit_courant;
        let mut sim = Simulation::new_without_stability_check(&t, 0.0).unwrap();
        let n = sim.particles();
        let mut r = noise(3);
        let u1: Vec<f64> = (0..n).map(|_| 1e-9 * r()).collect();
        let u3: Vec<f64> = (0..n).map(|_| 1e-9 * r()).collect();
        let z = vec![0.0; n];
        sim.set_fields(&u1, &u3, &z, &z);
        let res = sim.advance_to(4000.0 * sim.dt(), |_| {});
        assert_eq!(res.is_ok(), stable, "{f}: {res:?}");
    }
    // And the check refuses a step above it.
    let mut t = s.clone();
    t.solver.courant = 1.01 * limit_courant;
    assert!(Simulation::new(&t, 0.0).is_err());
}

/// Goal: the fixed-stencil sweep of formulation 2 (regular particles,
/// row bands over threads) is the reference path to round-off. Setup: the
/// paper's scene at l0 = 1 mm with the crack (contact engages from about
/// 20 us), 1,200 steps, one and two threads. Reference: the same scene
/// stepped by `step_reference` (the interaction lists of every particle).
/// Tolerance: 1e-12 of the largest displacement.
#[test]
fn the_fixed_stencil_sweep_is_the_reference_to_round_off() {
    for threads in [1u32, 2] {
        let mut s = exact(Scene::paper());
        s.mesh.spacing = 1e-3;
        s.solver.threads = threads;
        let (diff, scale, contact) = sweep_against_reference(&s, 1200);
        println!(
            "threads {threads}: max difference {:.2e} of max |u|, contact ratio reached {contact}",
            diff / scale
        );
        assert!(contact > 0.0);
        assert!(diff < 1e-12 * scale, "{diff} vs {scale}");
    }
}

/// Goal: the scene validation names what formulation 2 cannot do.
/// Reference: the conditions of src/engine/exact.rs (radius beyond sqrt 2,
/// a positive split; either geometric form); a material formulation 1
/// refuses (C55 above min(C11, C33) / 2) runs with formulation 2.
#[test]
fn formulation_2_validation_names_its_fields() {
    use mpscrack::engine::scene::{GeometricForm, Value};
    let mut s = Scene::paper();
    s.set("solver.formulation", Value::Integer(2)).unwrap();
    assert_eq!(s.solver.formulation, Formulation::Exact);
    assert_eq!(s.get("solver.formulation"), Some(Value::Integer(2)));
    assert!(s.set("solver.formulation", Value::Integer(4)).is_err());
    assert!(s.validate().unwrap().is_empty());
    let field = |s: &Scene| s.validate().unwrap_err().0[0].field;
    let mut t = s.clone();
    // The current configuration is allowed (src/engine/hyper.rs).
    t.solver.geometry = GeometricForm::Current;
    assert!(t.validate().unwrap().is_empty());
    let mut t = s.clone();
    t.mesh.radius = 1.4;
    assert_eq!(field(&t), "mesh.radius");
    let mut t = s.clone();
    t.material.C13 = -30e9; // |C13 - C55| = 36.5 GPa > sqrt(119 * 8.6) GPa
    assert_eq!(field(&t), "material.C55");
    // Shear-stiff: C55 = 10 GPa > C33 / 2 (formulation 1 refuses it).
    let mut t = s.clone();
    t.material.C55 = 10e9;
    t.mesh.spacing = 1e-3;
    assert!(t.validate().is_ok());
    t.solver.formulation = Formulation::Paper;
    assert_eq!(field(&t), "material.C55");
    // The resolution warning uses the true shear speed.
    let mut t = s.clone();
    t.mesh.spacing = 0.3e-3;
    let w = t.validate().unwrap();
    assert!(w[0].contains("particles per wavelength"), "{w:?}");
    t.solver.formulation = Formulation::Paper;
    assert!(t.validate().unwrap().is_empty());
}
