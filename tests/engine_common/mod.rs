//! What the engine tests share: the scenes of free plates and periodic
//! lattices, a deterministic noise, bit-identity checks and a run that
//! saves and restores its state on the way.
#![allow(dead_code)] // each test file uses some of them

use mpscrack::engine::run::run;
use mpscrack::engine::scene::{Formulation, GeometricForm, Probe};
use mpscrack::engine::{Scene, Simulation};

/// Both probes at the origin (where every lattice has a particle).
pub fn probes_at_origin(s: &mut Scene) {
    s.probe = Probe {
        x1: 0.0,
        x3: 0.0,
        ..Probe::default()
    };
    s.probe2 = s.probe.clone();
}

/// A free plate (no drive) of nx x nz particles at l0 = 1 mm with the
/// paper's material, formulation 2; the crack (6 mm, horizontal, through
/// the centre) optional.
pub fn free_plate(nx: usize, nz: usize, crack: bool) -> Scene {
    let l0 = 1e-3;
    let mut s = Scene::paper();
    s.solver.formulation = Formulation::Exact;
    s.mesh.spacing = l0;
    s.geometry.width = (nx - 1) as f64 * l0;
    s.geometry.height = (nz - 1) as f64 * l0;
    s.drive.width = 0.0;
    s.crack.enabled = crack;
    s.crack.x1 = s.geometry.width / 2.0;
    s.crack.x3 = s.geometry.height / 2.0;
    s.crack.length = 0.006;
    probes_at_origin(&mut s);
    s
}

/// A doubly periodic lattice of nx x nz particles at l0 = 1 mm with the
/// paper's material in `formulation`: no crack, no drive.
pub fn periodic(formulation: Formulation, nx: usize, nz: usize) -> Scene {
    let l0 = 1e-3;
    let mut s = Scene::paper();
    s.solver.formulation = formulation;
    s.crack.enabled = false;
    s.drive.width = 0.0;
    s.mesh.spacing = l0;
    s.geometry.periodic_x1 = true;
    s.geometry.periodic_x3 = true;
    s.geometry.width = nx as f64 * l0;
    s.geometry.height = nz as f64 * l0;
    probes_at_origin(&mut s);
    s
}

/// A deterministic pseudo-random sequence in [-0.5, 0.5).
pub fn noise(seed: u64) -> impl FnMut() -> f64 {
    let mut x = seed.wrapping_mul(0x9E3779B97F4A7C15) | 1;
    move || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    }
}

/// The bits of every value (a bit-identity check that tells -0 from 0 and
/// compares NaNs).
pub fn bits(f: &[f64]) -> Vec<u64> {
    f.iter().map(|x| x.to_bits()).collect()
}

/// A run with a detour: `a` steps 100 times, saves its state, steps 50
/// more, restores it and steps 200; `b` steps 300 times straight. A
/// restore that is exact leaves the two equal.
pub fn run_with_a_detour(a: &mut Simulation, b: &mut Simulation) {
    for _ in 0..100 {
        a.step();
    }
    let saved = a.state();
    for _ in 0..50 {
        a.step();
    }
    a.restore(&saved).unwrap();
    for _ in 0..200 {
        a.step();
    }
    for _ in 0..300 {
        b.step();
    }
}

/// `s` stepped `steps` times by its sweep and by `step_reference` (the
/// interaction lists of every particle): the largest difference of the
/// displacements, the largest displacement of the reference and the
/// largest contact ratio the sweep reached.
pub fn sweep_against_reference(s: &Scene, steps: usize) -> (f64, f64, f64) {
    let mut fast = Simulation::new(s, 0.0).unwrap();
    let mut refr = Simulation::new(s, 0.0).unwrap();
    let mut contact = 0.0f64;
    for _ in 0..steps {
        fast.step();
        refr.step_reference();
        contact = contact.max(fast.outputs().contact_ratio);
    }
    let (a1, a3) = fast.displacements();
    let (b1, b3) = refr.displacements();
    let scale = b1
        .iter()
        .chain(b3.iter())
        .fold(0.0f64, |m, v| m.max(v.abs()));
    let diff = a1
        .iter()
        .zip(b1.iter())
        .chain(a3.iter().zip(b3.iter()))
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    (diff, scale, contact)
}

/// Relative L2 difference of probe A's u3 between `lin` and the same scene
/// in the current configuration, both run to `stop` (in two threads).
pub fn form_difference(lin: &Scene, stop: f64) -> f64 {
    let mut cur = lin.clone();
    cur.solver.geometry = GeometricForm::Current;
    let (rl, rc) = std::thread::scope(|sc| {
        let h = sc.spawn(|| run(lin, stop, 2e-8, |_| {}).unwrap());
        (h.join().unwrap(), run(&cur, stop, 2e-8, |_| {}).unwrap())
    });
    let (a, b) = (rl.probe_u3(0), rc.probe_u3(0));
    let num: f64 = a.iter().zip(&b).map(|(x, y)| (x - y) * (x - y)).sum();
    let den: f64 = a.iter().map(|x| x * x).sum();
    (num / den).sqrt()
}

/// A plane wave of the periodic lattices: its kind and direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Wave {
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

/// Particles per wavelength of `w` at n per period (the 45-degree waves'
/// wavelength is the period / sqrt 2).
pub fn ppw(w: Wave, n: usize) -> f64 {
    match w {
        Wave::P45 | Wave::S45 => n as f64 / 2f64.sqrt(),
        _ => n as f64,
    }
}

/// (larger, vector), (smaller, vector) of a symmetric 2 x 2 [a, b, d]
/// (the matrix [[a, b], [b, d]]).
pub fn eig([a, b, d]: [f64; 3]) -> [(f64, [f64; 2]); 2] {
    let mid = (a + d) / 2.0;
    let r = (((a - d) / 2.0).powi(2) + b * b).sqrt();
    let vec = |l: f64| {
        let v = if b.abs() > 1e-300 {
            [b, l - a]
        } else if (l - a).abs() < (l - d).abs() {
            [1.0, 0.0]
        } else {
            [0.0, 1.0]
        };
        let n = v[0].hypot(v[1]);
        [v[0] / n, v[1] / n]
    };
    [(mid + r, vec(mid + r)), (mid - r, vec(mid - r))]
}

/// One Fourier mode at rest in `sim`: u = v 1e-9 (sin + 0.3 cos) of
/// `phase(position)`, then three steps; w^2 dt^2 from the recurrence
/// u_{n+1} + u_{n-1} = (2 - w^2 dt^2) u_n at particle 0 (the component
/// of the larger polarization), exact for a discrete eigenmode.
pub fn mode_w2dt2(sim: &mut Simulation, v: [f64; 2], phase: impl Fn([f64; 2]) -> f64) -> f64 {
    let lat = sim.lattice().clone();
    let np = lat.len();
    let (mut u1, mut u3) = (vec![0.0; np], vec![0.0; np]);
    for i in 0..np {
        let ph = phase(lat.position(i));
        let f = 1e-9 * (ph.sin() + 0.3 * ph.cos());
        u1[i] = v[0] * f;
        u3[i] = v[1] * f;
    }
    let zero = vec![0.0; np];
    sim.set_fields(&u1, &u3, &zero, &zero);
    let comp = usize::from(v[1].abs() > v[0].abs());
    let read = |sim: &Simulation| {
        let (a, b) = sim.displacements();
        [a[0], b[0]][comp]
    };
    let mut rec = vec![read(sim)];
    for _ in 0..3 {
        sim.step();
        rec.push(read(sim));
    }
    (2.0 * rec[2] - rec[3] - rec[1]) / rec[2]
}
