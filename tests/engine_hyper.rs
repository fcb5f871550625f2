//! Formulation 2 in the current configuration (src/engine/hyper.rs): the
//! discrete strain energy of formulation 2 with Green-Lagrange strains.
//! Its force is the exact gradient of that energy, it is invariant under
//! finite rigid rotations, and it reduces to formulation 2 (linearised) at
//! small amplitude.

use mpscrack::engine::run::run;
use mpscrack::engine::scene::{Formulation, GeometricForm, Probe};
use mpscrack::engine::{Scene, Simulation};

/// A free plate (no drive) of nx x nz particles at l0 = 1 mm with the
/// paper's material, formulation 2, current configuration; the crack
/// (6 mm, horizontal, through the centre) optional, contact off.
fn plate(nx: usize, nz: usize, crack: bool) -> Scene {
    let l0 = 1e-3;
    let mut s = Scene::paper();
    s.solver.formulation = Formulation::Exact;
    s.solver.geometry = GeometricForm::Current;
    s.solver.threads = 1;
    s.mesh.spacing = l0;
    s.geometry.width = (nx - 1) as f64 * l0;
    s.geometry.height = (nz - 1) as f64 * l0;
    s.drive.width = 0.0;
    s.crack.enabled = crack;
    s.crack.x1 = s.geometry.width / 2.0;
    s.crack.x3 = s.geometry.height / 2.0;
    s.crack.length = 0.006;
    s.crack.penalty = 0.0;
    s.probe = Probe { x1: 0.0, x3: 0.0 };
    s.probe2 = s.probe.clone();
    s
}

/// A deterministic pseudo-random sequence in [-0.5, 0.5).
fn noise(seed: u64) -> impl FnMut() -> f64 {
    let mut x = seed.wrapping_mul(0x9E3779B97F4A7C15) | 1;
    move || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    }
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
    let mut cur = lin.clone();
    cur.solver.geometry = GeometricForm::Current;
    let (rl, rc) = std::thread::scope(|sc| {
        let h = sc.spawn(|| run(&lin, 30e-6, 2e-8, |_| {}).unwrap());
        (h.join().unwrap(), run(&cur, 30e-6, 2e-8, |_| {}).unwrap())
    });
    let (a, b) = (rl.probe_u3(0), rc.probe_u3(0));
    let num: f64 = a.iter().zip(&b).map(|(x, y)| (x - y) * (x - y)).sum();
    let den: f64 = a.iter().map(|x| x * x).sum();
    (num / den).sqrt()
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
