//! The reaction of the plate on the driven face (`drive.force`, the
//! engine's `Outputs::drive_force`) and the face velocity (`drive.velocity`,
//! `Outputs::drive_v3`), against references that know nothing of the
//! engine's sums: a plane wave's radiation load, Newton's law for a plate
//! pushed slowly, and the energy the face put into the plate.
//!
//! The scene is one-dimensional: a strip periodic along x1 (16 particles
//! wide), driven face-wide in direct mode, no crack, so every particle row
//! moves as one and the waves are plane waves along x3 at
//! c_P = sqrt(C33 / rho).

use mpscrack::engine::scene::{DriveMode, Formulation, GeometricForm};
use mpscrack::engine::{Scene, Simulation};

const L0: f64 = 0.25e-3;
const COLUMNS: usize = 16;

/// The strip of `height` [m] in formulation `f` (precision `single`).
fn strip(f: Formulation, single: bool, height: f64) -> Scene {
    let mut s = Scene::paper();
    s.mesh.spacing = L0;
    s.geometry.width = COLUMNS as f64 * L0;
    s.geometry.height = height;
    s.geometry.periodic_x1 = true;
    s.crack.enabled = false;
    s.drive.mode = DriveMode::Direct;
    s.drive.x1 = s.geometry.width / 2.0;
    s.drive.width = s.geometry.width;
    s.probe.x1 = s.geometry.width / 2.0;
    s.probe.x3 = 0.0;
    s.probe2.x1 = s.geometry.width / 2.0;
    s.probe2.x3 = height / 2.0;
    s.solver.formulation = f;
    s.solver.single_precision = single;
    s.solver.threads = 1;
    s
}

/// The cases: formulation 1, 2 and 3, and 1 and 3 in single precision.
fn cases() -> [(&'static str, Formulation, bool); 5] {
    [
        ("1", Formulation::Paper, false),
        ("1 single", Formulation::Paper, true),
        ("2", Formulation::Exact, false),
        ("3", Formulation::HighOrder, false),
        ("3 single", Formulation::HighOrder, true),
    ]
}

/// The face width [m]: every column of the periodic strip.
fn face_width() -> f64 {
    COLUMNS as f64 * L0
}

/// Step `sim` to `t_end` with the face on u(t), v(t) = `face(t)` (the
/// direct drive set at every internal step to the line through the
/// value and the slope at its start, as an importer would); `each` sees
/// the simulation after every step.
fn drive(
    sim: &mut Simulation,
    t_end: f64,
    face: impl Fn(f64) -> (f64, f64),
    mut each: impl FnMut(&Simulation),
) {
    while sim.time() < t_end {
        let t = sim.time();
        let (u, v) = face(t);
        sim.set_input(u, v, t);
        sim.step();
        each(sim);
    }
}

/// A smooth start 0 -> 1 over [0, t_r] (raised cosine) and its integral.
fn onset(t: f64, t_r: f64) -> (f64, f64) {
    use std::f64::consts::PI;
    if t >= t_r {
        (1.0, t - t_r / 2.0)
    } else {
        let s = 0.5 * (1.0 - (PI * t / t_r).cos());
        let int = 0.5 * (t - t_r / PI * (PI * t / t_r).sin());
        (s, int)
    }
}

/// Goal: a face pushed into a thick plate at a constant velocity V feels
/// the plane wave's radiation load, the plate pushing it back outwards
/// (every sweep: the five cases and formulations 1 and 2 in the current
/// configuration).
/// Setup: the strip 30 mm high; the face velocity rises smoothly (raised
/// cosine, 1 us) to V = -0.01 m/s (into the plate), then stays; the
/// reaction is read from 3 us to 2 H / c_P - 3 us (19.5 us: the echo from
/// the bottom face is not back yet).
/// Reference: rho c_P |V| W per unit thickness, W the face width, c_P =
/// sqrt(C33 / rho) (uniaxial strain: the strip is periodic along x1).
/// Tolerance: 2e-4 in every sample of the window (measured 1.7e-5 to
/// 6.3e-5 across the formulations and precisions: the onset's dispersion),
/// and the sign: positive. And drive.velocity is the face velocity given
/// (1e-9; 1e-3 in single precision, measured 1.9e-13 and 4.2e-5).
#[test]
fn radiation_load_of_a_plane_wave() {
    let height = 30e-3;
    let v0: f64 = -0.01;
    let t_r = 1e-6;
    let current = [
        (
            "1 current",
            Formulation::Paper,
            false,
            GeometricForm::Current,
        ),
        (
            "2 current",
            Formulation::Exact,
            false,
            GeometricForm::Current,
        ),
    ];
    let linearised = cases().map(|(n, f, single)| (n, f, single, GeometricForm::Linearised));
    for (name, f, single, form) in linearised.into_iter().chain(current) {
        let mut s = strip(f, single, height);
        s.solver.geometry = form;
        let rho = s.material.density;
        let c = (s.material.C33 / rho).sqrt();
        let mut sim = Simulation::new(&s, 0.0).unwrap();
        let dt = sim.dt();
        let reference = rho * c * v0.abs() * face_width();
        let (t0, t1) = (3e-6, 2.0 * height / c - 3e-6);
        let (mut worst, mut samples) = (0.0f64, 0);
        let mut worst_v = 0.0f64;
        drive(
            &mut sim,
            t1,
            |t| {
                let (s, int) = onset(t, t_r);
                (v0 * int, v0 * s)
            },
            |sim| {
                let o = sim.outputs();
                // The step's start, whose reaction this is.
                let t = sim.time() - dt;
                if t >= t0 {
                    worst = worst.max((o.drive_force - reference).abs() / reference);
                    worst_v = worst_v.max((o.drive_v3 - v0).abs() / v0.abs());
                    samples += 1;
                }
            },
        );
        println!(
            "radiation load, formulation {name}: reference {reference:.6e} N/m, worst relative \
             error {worst:.3e} over {samples} steps; velocity error {worst_v:.1e}"
        );
        assert!(samples > 100, "{name}");
        assert!(worst < 2e-4, "formulation {name}: {worst:e}");
        let tol_v = if single { 1e-3 } else { 1e-9 };
        assert!(worst_v < tol_v, "formulation {name}: velocity {worst_v:e}");
    }
}

/// Goal: a plate pushed slowly (its transit time far below the time over
/// which the push changes) moves as a whole, and the reaction is the
/// force that accelerates it.
/// Setup: the strip 5 mm high (2 H / c_P = 3.3 us), free at the bottom;
/// the face's acceleration rises smoothly over 40 us to a0 = -20 m/s^2
/// (into the plate) and is read from 40 to 60 us, where it stays a0.
/// Reference: Newton's law, -M a0 with M the mass of the particles below
/// the driven row, measured through the engine's kinetic energy of a still
/// lattice (rho H W in formulations 1 and 2; 0.9842 rho H W in formulation
/// 3, whose driven row carries the summation-by-parts boundary weight).
/// Tolerance: 1 % (measured 4.9e-3 to 7.0e-3: the onset's ringing, period
/// 2 H / c_P, and the plate's quasi-static strain, of relative order
/// (H / (c T))^2).
#[test]
fn a_slow_push_accelerates_the_plate() {
    let height = 5e-3;
    let a0 = -20.0;
    let t_r = 40e-6;
    for (name, f, single) in cases() {
        let s = strip(f, single, height);
        let rho = s.material.density;
        let mut sim = Simulation::new(&s, 0.0).unwrap();
        let dt = sim.dt();
        let mass = rest_mass(&s);
        let continuum = rho * face_width() * height;
        let reference = -mass * a0;
        let (mut worst, mut samples) = (0.0f64, 0);
        drive(
            &mut sim,
            60e-6,
            |t| {
                // v = a0 int(onset), u = a0 int int(onset).
                let (_, int) = onset(t, t_r);
                let iint = if t >= t_r {
                    let (_, i_r) = onset(t_r, t_r);
                    // int of onset to t_r, then the line on.
                    integral_of_onset(t_r, t_r) + i_r * (t - t_r) + 0.5 * (t - t_r).powi(2)
                } else {
                    integral_of_onset(t, t_r)
                };
                (a0 * iint, a0 * int)
            },
            |sim| {
                let t = sim.time() - dt;
                if t >= t_r {
                    let o = sim.outputs();
                    worst = worst.max((o.drive_force - reference).abs() / reference);
                    samples += 1;
                }
            },
        );
        println!(
            "slow push, formulation {name}: M a = {reference:.6e} N/m (M = {:.6} rho H W), worst \
             relative error {worst:.3e} over {samples} steps",
            mass / continuum
        );
        assert!(samples > 100, "{name}");
        assert!(worst < 1e-2, "formulation {name}: {worst:e}");
    }
}

/// The mass [kg/m] of the particles of scene `s` below the driven row,
/// from the engine's kinetic energy of a still lattice (u = 0, so no
/// force) with v3 = 1 m/s on them: 1/2 M.
fn rest_mass(s: &Scene) -> f64 {
    let mut sim = Simulation::new(s, 0.0).unwrap();
    let n = sim.particles();
    let nx = sim.lattice().nx;
    let z = vec![0.0; n];
    let v3: Vec<f64> = (0..n).map(|i| if i < n - nx { 1.0 } else { 0.0 }).collect();
    sim.set_fields(&z, &z, &z, &v3);
    2.0 * sim.energy().kinetic
}

/// The integral over [0, t] of the onset's integral, t <= t_r.
fn integral_of_onset(t: f64, t_r: f64) -> f64 {
    use std::f64::consts::PI;
    let w = PI / t_r;
    0.5 * (0.5 * t * t + ((w * t).cos() - 1.0) / (w * w))
}

/// Goal: the work the face does on the plate is the energy the plate
/// holds.
/// Setup: the strip 30 mm high; a 3-cycle burst at 1 MHz, u3 = -A sin(2 pi
/// f t) with A = 10 nm, then the face held; at 5 us (the wave inside the
/// plate, the face at rest) the work W = -sum_k (F_k + F_{k+1}) / 2 v_k dt
/// over every internal step k, F_k its drive.force (the reaction at its
/// start), F_{k+1} the next step's and v_k its drive.velocity: the
/// trapezoidal rule, which is the scheme's own energy balance (the strain
/// energy is quadratic in u at the steps' ends).
/// Reference: the engine's energy() (kinetic + strain) at 5 us.
/// Tolerance: 1e-12 relative in double precision (measured 1.2e-15 to
/// 3.3e-15) and 1e-6 in single (8.0e-8, 1.6e-7). The reaction at each
/// step's start alone (a left-point sum) misses by 1.6 to 2.4 % here, first
/// order in dt (omega dt = 0.05): printed, not asserted.
#[test]
fn the_face_work_is_the_plate_energy() {
    use std::f64::consts::PI;
    let (a, f0, cycles) = (10e-9, 1e6, 3.0);
    for (name, f, single) in cases() {
        let s = strip(f, single, 30e-3);
        let mut sim = Simulation::new(&s, 0.0).unwrap();
        let dt = sim.dt();
        // The step's work by the trapezoidal rule on the reactions at its
        // ends (the step's own, at its start, and the next step's), and by
        // the reaction at its start alone.
        let (mut work, mut left) = (0.0, 0.0);
        let mut last: Option<(f64, f64)> = None;
        let end = cycles / f0;
        drive(
            &mut sim,
            5e-6,
            |t| {
                if t < end {
                    let w = 2.0 * PI * f0;
                    (-a * (w * t).sin(), -a * w * (w * t).cos())
                } else {
                    (0.0, 0.0)
                }
            },
            |sim| {
                let o = sim.outputs();
                if let Some((f, v)) = last {
                    work -= 0.5 * (f + o.drive_force) * v * dt;
                }
                left -= o.drive_force * o.drive_v3 * dt;
                last = Some((o.drive_force, o.drive_v3));
            },
        );
        // The last step's velocity is 0 (the face held): its work too.
        assert_eq!(last.unwrap().1, 0.0);
        let e = sim.energy().total();
        let rel = (work - e).abs() / e;
        println!(
            "energy, formulation {name}: work {work:.9e} J/m, energy {e:.9e} J/m, relative \
             difference {rel:.3e} (by the reaction at each step's start alone {:.3e})",
            (left - e).abs() / e
        );
        let tol = if single { 1e-6 } else { 1e-12 };
        assert!(rel < tol, "formulation {name}: {rel:e}");
    }
}

/// Goal: the reaction is bit-identical for any thread count (the sum runs
/// over the driven particles in their order, after the sweep).
/// Setup: the burst of the energy test, 300 steps, 1 and 2 threads, every
/// case. Reference: one thread. Tolerance: identical bits at every step.
#[test]
fn the_reaction_is_bit_identical_for_any_thread_count() {
    use std::f64::consts::PI;
    for (name, f, single) in cases() {
        let record = |threads: u32| {
            let mut s = strip(f, single, 30e-3);
            s.solver.threads = threads;
            let mut sim = Simulation::new(&s, 0.0).unwrap();
            let end = 300.0 * sim.dt();
            let mut out = vec![];
            drive(
                &mut sim,
                end,
                |t| {
                    let w = 2.0 * PI * 1e6;
                    (-10e-9 * (w * t).sin(), -10e-9 * w * (w * t).cos())
                },
                |sim| {
                    let o = sim.outputs();
                    out.push((o.drive_force.to_bits(), o.drive_v3.to_bits()));
                },
            );
            out
        };
        let one = record(1);
        assert!(one.iter().any(|&(f, _)| f64::from_bits(f) != 0.0), "{name}");
        assert_eq!(one, record(2), "formulation {name}");
    }
}
