//! Plane-wave verification on a doubly periodic strip: the scenes and
//! measurements that `tests/engine_waves.rs` and the accuracy report
//! (`fmu report`) share.
//!
//! A strip is periodic along and across the wave, 6 particles across and
//! one wavelength of `ppw` particles along it, without crack or drive. On a
//! periodic lattice a Fourier mode is an exact discrete eigenmode of the
//! linearised operator, so the recorded displacement of a standing mode
//! obeys u_{n+1} + u_{n-1} = 2 cos(theta) u_n and theta gives the measured
//! frequency exactly ([`measure`]); a travelling wave run for many steps
//! ([`travelling_wave`]) gives the waveform error after a fixed distance.

use super::scene::{Formulation, Probe, Value};
use super::solver::{EngineError, Simulation};
use super::Scene;
use std::f64::consts::PI;
use std::time::Instant;

/// Plane waves along a lattice axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Wave {
    /// P wave: u3 along x3.
    P3,
    /// P wave: u1 along x1.
    P1,
    /// S wave: u1, travelling along x3.
    S3,
}

impl Wave {
    pub const ALL: [Wave; 3] = [Wave::P3, Wave::P1, Wave::S3];

    /// A short description ("P along x3").
    pub fn label(self) -> &'static str {
        match self {
            Wave::P3 => "P along x3",
            Wave::P1 => "P along x1",
            Wave::S3 => "S along x3",
        }
    }
}

/// The formulations the scene knows, by their `solver.formulation` number
/// (1, 2, ...): every number the scene accepts, so a new formulation enters
/// the report without a change here.
pub fn formulations() -> Vec<(i32, Formulation)> {
    let mut s = Scene::paper();
    (1..=16)
        .filter_map(|n| {
            s.set("solver.formulation", Value::Integer(n))
                .ok()
                .map(|_| (n, s.solver.formulation))
        })
        .collect()
}

/// The exact speed of the 2D orthotropic continuum for a wave along an axis
/// [m/s]: sqrt(C33 / rho), sqrt(C11 / rho), sqrt(C55 / rho).
pub fn exact_speed(scene: &Scene, wave: Wave) -> f64 {
    let m = &scene.material;
    match wave {
        Wave::P3 => (m.C33 / m.density).sqrt(),
        Wave::P1 => (m.C11 / m.density).sqrt(),
        Wave::S3 => (m.C55 / m.density).sqrt(),
    }
}

/// The speed of the scene's formulation as a continuum (l0 -> 0) [m/s]:
/// the exact speed, except that formulation 1 (the paper's eq. 6, which
/// assumes irrotational motion) carries shear at sqrt(2 C55 / rho). Every
/// other formulation solves the exact equations.
pub fn continuum_speed(scene: &Scene, wave: Wave) -> f64 {
    let m = &scene.material;
    if wave == Wave::S3 && scene.solver.formulation == Formulation::Paper {
        (2.0 * m.C55 / m.density).sqrt()
    } else {
        exact_speed(scene, wave)
    }
}

/// The doubly periodic strip for `wave` at `ppw` particles per wavelength
/// and spacing `l0`, with the material and solver settings of `base`; no
/// crack, no drive, both probes at the origin particle.
pub fn strip(base: &Scene, wave: Wave, ppw: usize, l0: f64) -> Scene {
    let mut s = base.clone();
    s.crack.enabled = false;
    s.drive.width = 0.0;
    s.mesh.spacing = l0;
    s.geometry.periodic_x1 = true;
    s.geometry.periodic_x3 = true;
    let along = ppw as f64 * l0;
    let across = 6.0 * l0;
    match wave {
        Wave::P1 => {
            s.geometry.width = along;
            s.geometry.height = across;
        }
        Wave::P3 | Wave::S3 => {
            s.geometry.width = across;
            s.geometry.height = along;
        }
    }
    s.probe = Probe {
        x1: 0.0,
        x3: 0.0,
        ..Probe::default()
    };
    s.probe2 = s.probe.clone();
    s
}

/// The measured phase speed of one mode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhaseSpeed {
    /// omega / k, omega from the spatial operator's eigenvalue
    /// (omega^2 dt^2 = (2 u_n - u_{n+1} - u_{n-1}) / u_n): the spatial
    /// discretisation alone [m/s].
    pub spatial: f64,
    /// theta / (k dt), theta the phase advance per step of symplectic Euler:
    /// space and time discretisation together [m/s].
    pub full: f64,
    /// The phase advance per step theta [rad].
    pub theta: f64,
    /// The time step [s].
    pub dt: f64,
}

/// The displacement component and coordinate of a wave at particle i.
fn along(wave: Wave, p: [f64; 2]) -> f64 {
    match wave {
        Wave::P1 => p[0],
        Wave::P3 | Wave::S3 => p[1],
    }
}

/// The recorded component of particle i.
fn component(sim: &Simulation, wave: Wave, i: usize) -> f64 {
    match wave {
        Wave::P3 => sim.displacements().1[i],
        Wave::P1 | Wave::S3 => sim.displacements().0[i],
    }
}

/// Set the wave's component to `u` and its velocity to `v` (zero elsewhere).
fn set_wave(sim: &mut Simulation, wave: Wave, u: &[f64], v: &[f64]) {
    let zero = vec![0.0; u.len()];
    match wave {
        Wave::P3 => sim.set_fields(&zero, u, &zero, v),
        Wave::P1 | Wave::S3 => sim.set_fields(u, &zero, v, &zero),
    }
}

/// Phase speed of the mode of `ppw` particles per wavelength on `scene`
/// (a [`strip`]): a standing mode sin(k x) + 0.3 cos(k x) of amplitude
/// 1e-9 m (no node at the sampled particle), three steps.
pub fn measure(scene: &Scene, wave: Wave, ppw: usize) -> Result<PhaseSpeed, EngineError> {
    let mut sim = Simulation::new(scene, 0.0)?;
    let lat = sim.lattice().clone();
    let n = lat.len();
    let k = 2.0 * PI / (ppw as f64 * lat.l0);
    let u: Vec<f64> = (0..n)
        .map(|i| {
            let x = along(wave, lat.position(i));
            1e-9 * ((k * x).sin() + 0.3 * (k * x).cos())
        })
        .collect();
    set_wave(&mut sim, wave, &u, &vec![0.0; n]);
    let probe = 0; // the particle at the origin
    let mut rec = vec![component(&sim, wave, probe)];
    for _ in 0..3 {
        sim.step();
        rec.push(component(&sim, wave, probe));
    }
    // Symplectic Euler on one mode: u_{n+1} - 2 u_n + u_{n-1} = -(omega dt)^2 u_n.
    let dt = sim.dt();
    let w2dt2 = (2.0 * rec[2] - rec[3] - rec[1]) / rec[2];
    let omega = w2dt2.sqrt() / dt;
    let theta = (1.0 - w2dt2 / 2.0).acos();
    Ok(PhaseSpeed {
        spatial: omega / k,
        full: theta / (k * dt),
        theta,
        dt,
    })
}

/// A travelling wave run on a strip.
#[derive(Debug, Clone, PartialEq)]
pub struct Travelling {
    /// Steps run and the time reached [s].
    pub steps: u64,
    pub time: f64,
    /// The wave's component of every particle at the end [m].
    pub u: Vec<f64>,
    /// The coordinate along the wave of every particle [m].
    pub x: Vec<f64>,
    /// Wave number [1/m] and amplitude [m].
    pub k: f64,
    pub amplitude: f64,
    /// Particles and the wall time of the steps [s].
    pub particles: usize,
    pub wall_seconds: f64,
}

impl Travelling {
    /// Relative L2 difference of the record from the travelling wave
    /// A sin(k x - k c t) of speed `c` at the final time, over every particle.
    pub fn error_against(&self, c: f64) -> f64 {
        let (mut num, mut den) = (0.0, 0.0);
        for (&u, &x) in self.u.iter().zip(&self.x) {
            let e = self.amplitude * (self.k * x - self.k * c * self.time).sin();
            num += (u - e) * (u - e);
            den += e * e;
        }
        (num / den).sqrt()
    }

    /// Wall time per particle and step [s].
    pub fn seconds_per_particle_step(&self) -> f64 {
        self.wall_seconds / (self.particles as f64 * self.steps.max(1) as f64)
    }
}

/// A travelling wave u = A sin(k x - omega t), A = 1e-9 m, on `scene` (a
/// [`strip`]) for the steps closest to `distance` / `c_travel`. The initial
/// velocity (at -dt/2) is that of the discrete mode of phase advance
/// `theta` per step (from [`measure`]), so the run carries the one
/// travelling mode and its error is the propagation error alone.
pub fn travelling_wave(
    scene: &Scene,
    wave: Wave,
    ppw: usize,
    theta: f64,
    distance: f64,
    c_travel: f64,
) -> Result<Travelling, EngineError> {
    let mut sim = Simulation::new(scene, 0.0)?;
    let lat = sim.lattice().clone();
    let n = lat.len();
    let k = 2.0 * PI / (ppw as f64 * lat.l0);
    let a = 1e-9;
    let dt = sim.dt();
    let x: Vec<f64> = (0..n).map(|i| along(wave, lat.position(i))).collect();
    let u: Vec<f64> = x.iter().map(|&x| a * (k * x).sin()).collect();
    // u_{-1} = A sin(k x + theta); v_{-1/2} = (u_0 - u_{-1}) / dt.
    let v: Vec<f64> = x
        .iter()
        .zip(&u)
        .map(|(&x, &u0)| (u0 - a * (k * x + theta).sin()) / dt)
        .collect();
    set_wave(&mut sim, wave, &u, &v);
    let steps = (distance / c_travel / dt).round().max(1.0) as u64;
    let start = Instant::now();
    for _ in 0..steps {
        sim.step();
    }
    let wall_seconds = start.elapsed().as_secs_f64();
    let u = (0..n).map(|i| component(&sim, wave, i)).collect();
    Ok(Travelling {
        steps,
        time: steps as f64 * dt,
        u,
        x,
        k,
        amplitude: a,
        particles: n,
        wall_seconds,
    })
}

/// The relative L2 difference of two travelling waves of equal amplitude
/// whose phases differ by `phase` [rad], sampled over whole wavelengths:
/// 2 |sin(phase / 2)|.
pub fn waveform_error_from_phase(phase: f64) -> f64 {
    2.0 * (0.5 * phase).sin().abs()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formulation_one_is_listed_and_shear_speeds_differ() {
        let f = formulations();
        assert_eq!(f[0], (1, Formulation::Paper));
        let s = Scene::paper();
        assert!((continuum_speed(&s, Wave::S3) - 2850.4).abs() < 0.05);
        assert!((exact_speed(&s, Wave::S3) - 2015.6).abs() < 0.05);
        assert_eq!(continuum_speed(&s, Wave::P1), exact_speed(&s, Wave::P1));
    }

    #[test]
    fn a_travelling_wave_run_matches_its_phase_error() {
        let base = Scene::paper();
        let scene = strip(&base, Wave::P3, 10, 1e-3);
        let m = measure(&scene, Wave::P3, 10).unwrap();
        let c = exact_speed(&base, Wave::P3);
        let run = travelling_wave(&scene, Wave::P3, 10, m.theta, 3.0 * 10e-3, c).unwrap();
        let k = run.k;
        let phase = (m.theta / m.dt - k * c) * run.time;
        let derived = waveform_error_from_phase(phase);
        let measured = run.error_against(c);
        assert!((measured - derived).abs() < 1e-6, "{measured} vs {derived}");
    }
}

/// What [`auto_spacing`] chose.
#[derive(Debug, Clone, PartialEq)]
pub struct AutoSpacing {
    /// The spacing [m].
    pub l0: f64,
    /// The wave that set it, its particles per wavelength at the harmonic
    /// and its measured phase-speed error there.
    pub wave: Wave,
    pub ppw: usize,
    pub error: f64,
    /// The line for the log.
    pub note: String,
}

/// The spacing a scene with `mesh.spacing = 0` gets: the largest l0 at
/// which every plane wave of the scene's formulation (P along x3 and x1, S
/// along x3) at `mesh.harmonics` times the drive frequency has a phase
/// speed error (space and time discretisation together, at the scene's
/// Courant number) of at most `mesh.accuracy`, rounded down to three
/// significant digits.
///
/// The errors are measured, not assumed: for each wave, standing modes on
/// periodic strips ([`measure`], a few milliseconds each) at whole numbers
/// of particles per wavelength, from the second-order estimate
/// 20 sqrt(e_20 / accuracy) up to the first that meets the accuracy (the
/// error falls monotonically with ppw; second order holds only
/// asymptotically).
pub fn auto_spacing(scene: &Scene) -> Result<AutoSpacing, EngineError> {
    const REFERENCE_PPW: usize = 20;
    let mut base = scene.clone();
    base.solver.threads = 1;
    base.cracks.clear();
    let f = f64::from(scene.mesh.harmonics) * scene.drive.frequency;
    let target = scene.mesh.accuracy;
    let error_at = |wave: Wave, ppw: usize| -> Result<f64, EngineError> {
        let s = strip(&base, wave, ppw, 1e-3);
        let m = measure(&s, wave, ppw)?;
        Ok((m.full / continuum_speed(&base, wave) - 1.0).abs())
    };
    let mut best: Option<(f64, Wave, usize, f64, f64)> = None;
    for wave in Wave::ALL {
        let e20 = error_at(wave, REFERENCE_PPW)?;
        let mut ppw = ((REFERENCE_PPW as f64 * (e20 / target).sqrt()).floor() as usize).max(4);
        let mut e = error_at(wave, ppw)?;
        while e > target {
            ppw += 1;
            e = error_at(wave, ppw)?;
        }
        let l0 = continuum_speed(&base, wave) / f / ppw as f64;
        if best.is_none_or(|b| l0 < b.0) {
            best = Some((l0, wave, ppw, e, e20));
        }
    }
    let (l0, wave, ppw, error, e20) = best.expect("three waves");
    let digits = 10f64.powf(l0.log10().floor() - 2.0);
    let l0 = (l0 / digits).floor() * digits;
    let note = format!(
        "mesh.spacing = 0 (automatic): l0 = {l0:.4e} m, set by the {} wave at {} x {} Hz: {ppw} particles per wavelength give a phase speed error of {:.3} % within mesh.accuracy = {target} ({:.3} % at {REFERENCE_PPW})",
        wave.label(),
        scene.mesh.harmonics,
        scene.drive.frequency,
        error * 100.0,
        e20 * 100.0
    );
    Ok(AutoSpacing {
        l0,
        wave,
        ppw,
        error,
        note,
    })
}

/// dt^2 / 12 (v . W'' v + |grad W|^2_{M^-1}) at the current state [J/m]:
/// the O(dt^2) term by which the Stormer-Verlet modified energy exceeds
/// the leapfrog energy of [`Simulation::energy`] (v the synchronous velocity
/// v_{k-1/2} + dt a / 2; the held top face excluded; W'' v by a central
/// difference of the acceleration).
/// Shared by `tests/engine_hyper.rs` and `examples/large_drive_energy.rs`.
pub fn modified_energy_term(sim: &Simulation) -> f64 {
    let mut p = sim.clone();
    let h = sim.dt();
    let s = sim.scene();
    let l0 = sim.lattice().l0;
    let m = s.material.density * l0 * l0;
    let (u1, u3) = sim.displacements();
    let (w1, w3) = sim.velocities();
    let n = u1.len();
    let held: Vec<bool> = sim
        .lattice()
        .positions()
        .iter()
        .map(|q| {
            s.drive.width > 0.0
                && (q[1] - s.geometry.height).abs() < 1e-9 * l0
                && (q[0] - s.drive.x1).abs() <= s.drive.width / 2.0 + 1e-9 * l0
        })
        .collect();
    let (a1, a3) = p.acceleration();
    let v1: Vec<f64> = (0..n).map(|i| w1[i] + 0.5 * h * a1[i]).collect();
    let v3: Vec<f64> = (0..n)
        .map(|i| {
            if held[i] {
                0.0
            } else {
                w3[i] + 0.5 * h * a3[i]
            }
        })
        .collect();
    let vmax = v1.iter().chain(&v3).fold(0.0f64, |a, b| a.max(b.abs()));
    if vmax == 0.0 {
        return 0.0;
    }
    let eps = 1e-6 * l0 / vmax;
    let z = vec![0.0; n];
    let mut hv = |sign: f64| {
        let x1: Vec<f64> = (0..n).map(|i| u1[i] + sign * eps * v1[i]).collect();
        let x3: Vec<f64> = (0..n).map(|i| u3[i] + sign * eps * v3[i]).collect();
        p.set_fields(&x1, &x3, &z, &z);
        p.acceleration()
    };
    let (b1, b3) = hv(1.0);
    let (c1, c3) = hv(-1.0);
    let mut sum = 0.0;
    for i in 0..n {
        sum -= m * (v1[i] * (b1[i] - c1[i]) + v3[i] * (b3[i] - c3[i])) / (2.0 * eps);
        sum += m * (a1[i] * a1[i] + if held[i] { 0.0 } else { a3[i] * a3[i] });
    }
    h * h / 12.0 * sum
}
