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

use mpscrack::engine::exact::Split;
use mpscrack::engine::kernel::{lattice_offsets, weight};
use mpscrack::engine::scene::{Formulation, Probe};
use mpscrack::engine::{Scene, Simulation};
use std::f64::consts::PI;

fn exact(mut s: Scene) -> Scene {
    s.solver.formulation = Formulation::Exact;
    s
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Wave {
    /// qP along x1 (u1).
    P1,
    /// qP along x3 (u3).
    P3,
    /// qSV along x3 (u1).
    S3,
    /// qSV along x1 (u3).
    S1,
    /// qP at 45 degrees.
    P45,
    /// qSV at 45 degrees.
    S45,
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

/// Eigenpairs of a symmetric 2 x 2 matrix: (larger, vector), (smaller, vector).
fn eig(d: [[f64; 2]; 2]) -> ((f64, [f64; 2]), (f64, [f64; 2])) {
    let (a, b, c) = (d[0][0], d[0][1], d[1][1]);
    let mid = (a + c) / 2.0;
    let r = (((a - c) / 2.0).powi(2) + b * b).sqrt();
    let vec = |l: f64| {
        let v = if b.abs() > 1e-300 {
            [b, l - a]
        } else if (l - a).abs() < (l - c).abs() {
            [1.0, 0.0]
        } else {
            [0.0, 1.0]
        };
        let n = (v[0] * v[0] + v[1] * v[1]).sqrt();
        [v[0] / n, v[1] / n]
    };
    ((mid + r, vec(mid + r)), (mid - r, vec(mid - r)))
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
    let ((lp, vp), (ls, vs)) = eig(symbol(k));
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
    let mut s = exact(Scene::paper());
    s.crack.enabled = false;
    s.drive.width = 0.0;
    s.mesh.spacing = l0;
    s.solver.courant = courant;
    s.geometry.periodic_x1 = true;
    s.geometry.periodic_x3 = true;
    s.geometry.width = nx as f64 * l0;
    s.geometry.height = nz as f64 * l0;
    s.probe = Probe { x1: 0.0, x3: 0.0 };
    s.probe2 = s.probe.clone();
    let mut sim = Simulation::new(&s, 0.0).unwrap();
    let lat = sim.lattice().clone();
    let np = lat.len();
    let (mut u1, mut u3) = (vec![0.0; np], vec![0.0; np]);
    for i in 0..np {
        let p = lat.position(i);
        let ph = k[0] * p[0] / l0 + k[1] * p[1] / l0;
        let f = 1e-9 * (ph.sin() + 0.3 * ph.cos());
        u1[i] = v[0] * f;
        u3[i] = v[1] * f;
    }
    let zero = vec![0.0; np];
    sim.set_fields(&u1, &u3, &zero, &zero);
    let comp = usize::from(v[1].abs() > v[0].abs());
    let read = |sim: &Simulation| {
        let (a, b) = sim.displacements();
        if comp == 0 {
            a[0]
        } else {
            b[0]
        }
    };
    let mut rec = vec![read(&sim)];
    for _ in 0..3 {
        sim.step();
        rec.push(read(&sim));
    }
    let dt = sim.dt();
    let w2dt2 = (2.0 * rec[2] - rec[3] - rec[1]) / rec[2];
    let kk = (k[0] * k[0] + k[1] * k[1]).sqrt() / l0;
    let omega = w2dt2.sqrt() / dt;
    let theta = (1.0 - w2dt2 / 2.0).acos();
    (omega / kk, theta / (kk * dt), pred)
}

/// Particles per wavelength of a wave at `n` particles per period.
fn ppw(w: Wave, n: usize) -> f64 {
    match w {
        Wave::P45 | Wave::S45 => n as f64 / 2f64.sqrt(),
        _ => n as f64,
    }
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
