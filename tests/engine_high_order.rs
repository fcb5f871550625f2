//! Formulation 3 (the exact orthotropic equations by SBP operators of order
//! six, src/engine/high_order/) against exact references, and its sweep
//! against its reference path.
//!
//! Plane waves: a doubly periodic lattice holds one Fourier mode with the
//! polarization of the operator's symbol (an exact discrete eigenmode), so
//! three steps of the recurrence u_{n+1} + u_{n-1} = (2 - w^2 dt^2) u_n
//! give the measured frequency. The reference is the Christoffel speed of
//! the exact equations (qP, qSV along both axes and at 45 degrees); the
//! goal of issue 18 is a phase error of at most 0.1 % at 10 particles per
//! wavelength with an observed order of at least 3.5.

mod engine_common;

use engine_common::{eig, mode_w2dt2, periodic, ppw, Wave};
use mpscrack::engine::high_order::{HighOrder, Layout, Material};
use mpscrack::engine::scene::Formulation;
use mpscrack::engine::{Scene, Simulation};
use std::f64::consts::PI;

fn high(mut s: Scene) -> Scene {
    s.solver.formulation = Formulation::HighOrder;
    s
}

fn material() -> Material {
    let m = Scene::paper().material;
    Material {
        rho: m.density,
        c11: m.C11,
        c13: m.C13,
        c33: m.C33,
        c55: m.C55,
    }
}

const WAVES: [Wave; 6] = [Wave::P1, Wave::P3, Wave::S1, Wave::S3, Wave::P45, Wave::S45];

/// The Christoffel speed of the exact equations for wave vector k.
fn christoffel(w: Wave, k: [f64; 2]) -> f64 {
    let m = material();
    let kk = k[0].hypot(k[1]);
    let (c, s) = (k[0] / kk, k[1] / kk);
    let g = [
        m.c11 * c * c + m.c55 * s * s,
        (m.c13 + m.c55) * c * s,
        m.c55 * c * c + m.c33 * s * s,
    ];
    let [(p, _), (sv, _)] = eig(g);
    match w {
        Wave::P1 | Wave::P3 | Wave::P45 => (p / m.rho).sqrt(),
        _ => (sv / m.rho).sqrt(),
    }
}

/// The measured spatial phase speed of `w` at `n` particles per period
/// (l0 = 1 mm), and the speed its symbol predicts.
fn measure(w: Wave, n: usize) -> (f64, f64, [f64; 2]) {
    let l0 = 1e-3;
    let q = 2.0 * PI / n as f64;
    let (k, (nx, nz)) = match w {
        Wave::P1 | Wave::S1 => ([q, 0.0], (n, 8)),
        Wave::P3 | Wave::S3 => ([0.0, q], (8, n)),
        Wave::P45 | Wave::S45 => ([q, q], (n, n)),
    };
    // The symbol of the operator on a lattice large enough to have an
    // interior stencil.
    let lay = Layout::new(24, 24, [false, false], &[]).unwrap();
    let op = HighOrder::new(lay, material(), l0, 3).unwrap();
    let [big, small] = eig(op.symbol(k[0], k[1]).unwrap());
    let (lambda, v) = match w {
        Wave::P1 | Wave::P3 | Wave::P45 => big,
        _ => small,
    };
    let kk = k[0].hypot(k[1]) / l0;
    let predicted = lambda.sqrt() / kk;
    let mut s = periodic(Formulation::HighOrder, nx, nz);
    s.solver.courant = 0.3;
    let mut sim = Simulation::new(&s, 0.0).unwrap();
    let w2dt2 = mode_w2dt2(&mut sim, v, |p| (k[0] * p[0] + k[1] * p[1]) / l0);
    let omega = w2dt2.sqrt() / sim.dt();
    (omega / kk, predicted, k)
}

#[test]
fn plane_waves_meet_a_tenth_of_a_percent_at_ten_particles_per_wavelength() {
    for w in WAVES {
        // 10 particles per wavelength (14 per period at 45 degrees: 9.9).
        let (n10, n20) = match w {
            Wave::P45 | Wave::S45 => (14, 28),
            _ => (10, 20),
        };
        let (c10, p10, k10) = measure(w, n10);
        let (c20, _, k20) = measure(w, n20);
        // The time step runs the operator of the symbol.
        assert!(
            (c10 / p10 - 1.0).abs() < 1e-9,
            "{w:?}: {c10} vs symbol {p10}"
        );
        let e10 = c10 / christoffel(w, k10) - 1.0;
        let e20 = c20 / christoffel(w, k20) - 1.0;
        let order = (e10 / e20).abs().ln() / (ppw(w, n20) / ppw(w, n10)).ln();
        println!(
            "{w:?}: phase speed error {:+.3e} at {:.1} ppw, {:+.3e} at {:.1} ppw, order {order:.2}",
            e10,
            ppw(w, n10),
            e20,
            ppw(w, n20)
        );
        assert!(e10.abs() <= 1e-3, "{w:?}: {e10:.3e} at 10 ppw");
        // The order where the error is above round-off.
        if e20.abs() > 1e-10 {
            assert!(order >= 3.5, "{w:?}: observed order {order:.2}");
        }
    }
}

/// The small box (crack clapping within a few periods) for formulation 3.
fn small_box() -> Scene {
    let mut s = high(Scene::small_box());
    s.solver.threads = 1;
    s
}

fn run(s: &Scene, steps: usize, prepare: impl FnOnce(&mut Simulation)) -> Vec<f64> {
    let mut sim = Simulation::new(s, 0.0).unwrap();
    prepare(&mut sim);
    for _ in 0..steps {
        sim.step();
    }
    let (u1, u3) = sim.displacements();
    u1.iter().chain(u3.iter()).copied().collect()
}

#[test]
fn the_sweep_is_its_reference_bit_for_bit_at_every_thread_count_and_simd_level() {
    let s = small_box();
    let steps = 400;
    let mut sim = Simulation::new(&s, 0.0).unwrap();
    for _ in 0..steps {
        sim.step_reference();
    }
    let (u1, u3) = sim.displacements();
    let reference: Vec<f64> = u1.iter().chain(u3.iter()).copied().collect();
    assert!(reference.iter().any(|&u| u != 0.0));
    assert_eq!(run(&s, steps, |_| {}), reference, "sweep, one thread");
    let mut two = s.clone();
    two.solver.threads = 2;
    assert_eq!(run(&two, steps, |_| {}), reference, "two threads");
    mpscrack::simd::set_max_level(mpscrack::simd::Level::Baseline);
    let base = run(&s, steps, |_| {});
    mpscrack::simd::set_max_level(mpscrack::simd::Level::Avx512);
    assert_eq!(base, reference, "no SIMD");
}

/// The discrete energy of the clapping crack: symplectic Euler with the
/// energy-consistent contact keeps it within a small band after the burst
/// (the drive holds the face still then).
#[test]
fn the_energy_of_a_clapping_crack_stays_put() {
    let s = small_box();
    let mut sim = Simulation::new(&s, 0.0).unwrap();
    let burst = s.drive.cycles / s.drive.frequency + 1e-6;
    sim.advance_to(burst, |_| {}).unwrap();
    let e0 = sim.energy().total();
    let mut worst: f64 = 0.0;
    let mut closed = false;
    for k in 1..=20 {
        sim.advance_to(burst + k as f64 * 1e-6, |_| {}).unwrap();
        worst = worst.max((sim.energy().total() / e0 - 1.0).abs());
        closed |= sim.outputs().contact_ratio > 0.0;
    }
    println!("energy drift over 20 us after the burst: {worst:.2e}");
    assert!(closed, "the crack must clap in this scene");
    assert!(worst < 1e-3, "energy drift {worst:.2e}");
}

/// Without contact the discrete energy is conserved: free surfaces and
/// free crack faces (the crack open: no pair in penetration is pushed
/// when the faces never touch, so a gap keeps them apart), the driven face
/// held still after the burst.
#[test]
fn the_energy_without_contact_is_conserved() {
    for crack in [false, true] {
        let mut s = small_box();
        s.crack.enabled = crack;
        s.crack.gap = 0.5 * s.mesh.spacing;
        let mut sim = Simulation::new(&s, 0.0).unwrap();
        let burst = s.drive.cycles / s.drive.frequency + 1e-6;
        sim.advance_to(burst, |_| {}).unwrap();
        let e0 = sim.energy().total();
        let mut worst: f64 = 0.0;
        for k in 1..=10 {
            sim.advance_to(burst + k as f64 * 1e-6, |_| {}).unwrap();
            worst = worst.max((sim.energy().total() / e0 - 1.0).abs());
            assert_eq!(sim.outputs().contact_ratio, 0.0, "the faces must not touch");
        }
        println!("crack {crack}: energy drift over 10 us after the burst {worst:.2e}");
        assert!(worst < 1e-9, "crack {crack}: energy drift {worst:.2e}");
    }
}

/// Single precision is formulation 1's and 3's: formulation 2 runs in
/// double precision with a note naming the parameter and the formulation.
#[test]
fn single_precision_falls_back_naming_the_formulation() {
    let mut s = small_box();
    s.solver.formulation = Formulation::Exact;
    s.solver.single_precision = true;
    let sim = Simulation::new(&s, 0.0).expect("runs in double precision");
    assert!(!sim.single_precision());
    assert!(
        sim.notes()
            .iter()
            .any(|n| n.contains("solver.singlePrecision")
                && n.contains("formulation 2")
                && n.contains("double precision")),
        "{:?}",
        sim.notes()
    );
    s.solver.formulation = Formulation::HighOrder;
    let sim = Simulation::new(&s, 0.0).unwrap();
    assert!(sim.single_precision());
    assert!(!sim
        .notes()
        .iter()
        .any(|n| n.contains("solver.singlePrecision")));
}
