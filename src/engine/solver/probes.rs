//! The outputs: the two probes' bilinear reads of the displacement and
//! velocity fields and the running harmonic analysis of their u3, the
//! crack's mean opening and contact ratio, the driven face's u3 and the
//! friction energy, at each step and interpolated to a communication time.
//!
//! The velocity of step k is the one symplectic Euler moved the particles
//! by, u_k = u_{k-1} + dt v_k (eq. 8; the driven face's likewise): second
//! order at t_k - dt/2. Interpolated like the displacements, the output at
//! a time t is thus the velocity at t - dt/2.
//!
//! The harmonic analysis sums the exact-bin Fourier transforms of each
//! probe's u3 at f0, 2 f0 and 3 f0 ([`Dft`], the sums of
//! [`crate::engine::analysis`]) over the samples of the internal steps in
//! the probe's gate, one sample a step: per probe and frequency 2
//! multiplications and 2 additions for the sum, 4 and 2 for the phasor's
//! rotation, 3 and 1 and a square root for the output's magnitude, and a
//! sin_cos every 1024 samples (docs/method.md, "Probes and outputs").

use super::*;
use crate::engine::analysis::{bounded_db, Dft, Gate};

/// What the probes and crack diagnostics read at one time.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Outputs {
    /// Probe A displacement u1, u3 [m].
    pub probe: [f64; 2],
    /// Second probe displacement u1, u3 [m].
    pub probe2: [f64; 2],
    /// Mean normal opening of the crack face pairs [m] (0 without a crack).
    pub opening: f64,
    /// Fraction of face pairs in contact (pressed together by more than
    /// [`CONTACT_REPORT_THRESHOLD`] l0) [1].
    pub contact_ratio: f64,
    /// The top-face displacement u3 applied by the drive [m].
    pub drive_u3: f64,
    /// Energy dissipated by friction on the crack faces since the start,
    /// per unit thickness [J/m].
    pub friction_energy: f64,
    /// The reaction of the plate on the driven face [N/m, per unit
    /// thickness]: the sum over the driven particles of m a3 by the
    /// operator at the start of the step (before the drive's constraint),
    /// positive when the plate pushes the face along +x3 (outwards); 0
    /// before the first step.
    pub drive_force: f64,
    /// The driven face's velocity v3 of the step [m/s] ((u_k - u_{k-1}) /
    /// dt, the velocity the drive gave it).
    pub drive_v3: f64,
    /// Probe A velocity v1, v3 [m/s].
    pub probe_v: [f64; 2],
    /// Second probe velocity v1, v3 [m/s].
    pub probe2_v: [f64; 2],
    /// Per probe (A, second) the magnitudes |X(n f0)| dt of the Fourier
    /// sums of its gated u3 samples so far at f0, 2 f0, 3 f0 [m s]
    /// (0 before the gate's first sample).
    pub spectrum: [[f64; 3]; 2],
}

/// A sample at t_k counts as reached at a time t within this fraction of
/// dt before it (the tolerance of [`Simulation::advance_to`]).
const REACHED: f64 = 1e-6;

impl Outputs {
    /// The outputs at the fraction `t` of the step from `a` to `b`: the
    /// fields linearly, the harmonic analysis as of the last sample
    /// reached (`b`'s only at the step's end).
    pub(super) fn lerp(a: &Outputs, b: &Outputs, t: f64) -> Outputs {
        let l = |x: f64, y: f64| x + (y - x) * t;
        let l2 = |x: [f64; 2], y: [f64; 2]| [l(x[0], y[0]), l(x[1], y[1])];
        Outputs {
            probe: l2(a.probe, b.probe),
            probe2: l2(a.probe2, b.probe2),
            opening: l(a.opening, b.opening),
            contact_ratio: l(a.contact_ratio, b.contact_ratio),
            drive_u3: l(a.drive_u3, b.drive_u3),
            friction_energy: l(a.friction_energy, b.friction_energy),
            drive_force: l(a.drive_force, b.drive_force),
            drive_v3: l(a.drive_v3, b.drive_v3),
            probe_v: l2(a.probe_v, b.probe_v),
            probe2_v: l2(a.probe2_v, b.probe2_v),
            spectrum: if t >= 1.0 - REACHED {
                b.spectrum
            } else {
                a.spectrum
            },
        }
    }

    /// The level of harmonic `n` (2 or 3) of probe `probe` (0 = A, 1 = the
    /// second) against f0 [dB], from the gated samples so far:
    /// [`bounded_db`], the floor of -300 dB before the gate has a sample
    /// with content at f0.
    pub fn harmonic_db(&self, probe: usize, n: usize) -> f64 {
        let s = &self.spectrum[probe];
        bounded_db(s[n - 1], s[0])
    }
}

/// The running harmonic analysis of the probes' u3: per probe its gate as
/// step numbers and the Fourier sums at f0, 2 f0, 3 f0 of the samples in
/// it so far.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Listener {
    /// Per probe the steps k (since the start) whose samples are in the
    /// gate: first <= k < last, as [`Gate::apply`] selects them from a
    /// record of every step.
    gates: [(u64, u64); 2],
    /// Per probe the sums at f0, 2 f0, 3 f0.
    pub(super) sums: [[Dft; 3]; 2],
}

impl Listener {
    /// The analysis of a scene's probes at time step dt, no samples yet.
    pub(super) fn new(scene: &Scene, dt: f64) -> Listener {
        let gate = |p: &crate::engine::scene::Probe| {
            let (first, last) = Gate {
                start: p.gate_start,
                end: p.gate_end,
            }
            .sample_range(0.0, dt);
            // Whole numbers >= 0; `as` saturates the open end.
            (first as u64, last as u64)
        };
        Listener {
            gates: [gate(&scene.probe), gate(&scene.probe2)],
            sums: [Listener::empty(scene.drive.frequency, dt); 2],
        }
    }

    fn empty(f0: f64, dt: f64) -> [Dft; 3] {
        [1.0, 2.0, 3.0].map(|n| Dft::new(n * f0, dt))
    }

    /// Take the samples x (probe A's u3, the second's) of step k; update
    /// the magnitudes `spectrum` of the probes that took one.
    #[inline]
    fn take(&mut self, k: u64, x: [f64; 2], dt: f64, spectrum: &mut [[f64; 3]; 2]) {
        for p in 0..2 {
            let (first, last) = self.gates[p];
            if k >= first && k < last {
                for (d, a) in self.sums[p].iter_mut().zip(&mut spectrum[p]) {
                    d.push(x[p]);
                    *a = d.amplitude(dt);
                }
            }
        }
    }
}

/// Bilinear interpolation from four particles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct ProbeStencil {
    idx: [u32; 4],
    w: [f64; 4],
}

impl ProbeStencil {
    pub(super) fn new(lat: &Lattice, x1: f64, x3: f64) -> Self {
        let fx = (x1 / lat.l0).clamp(0.0, (lat.nx - 1) as f64);
        let fz = (x3 / lat.l0).clamp(0.0, (lat.nz - 1) as f64);
        let ix = (fx.floor() as usize).min(lat.nx - 2);
        let iz = (fz.floor() as usize).min(lat.nz - 2);
        let (tx, tz) = (fx - ix as f64, fz - iz as f64);
        let i = iz * lat.nx + ix;
        ProbeStencil {
            idx: [
                i as u32,
                (i + 1) as u32,
                (i + lat.nx) as u32,
                (i + lat.nx + 1) as u32,
            ],
            w: [
                (1.0 - tx) * (1.0 - tz),
                tx * (1.0 - tz),
                (1.0 - tx) * tz,
                tx * tz,
            ],
        }
    }

    #[inline]
    pub(super) fn read<T: Real>(&self, f: &[T]) -> f64 {
        let mut s = 0.0;
        for k in 0..4 {
            if self.w[k] != 0.0 {
                s += self.w[k] * f[self.idx[k] as usize].wide();
            }
        }
        s
    }
}

impl Simulation {
    /// The outputs of the current state.
    pub(super) fn measure(&self) -> Outputs {
        match &self.single {
            Some(f) => self.measure_in(&f.u1, &f.u3, &f.v1, &f.v3),
            None => self.measure_in(&self.u1, &self.u3, &self.v1, &self.v3),
        }
    }

    /// The outputs of the displacements u1, u3 and velocities v1, v3
    /// (either precision); the harmonic analysis as it stands
    /// ([`Simulation::listen`] adds the step's sample).
    pub(super) fn measure_in<T: Real>(&self, u1: &[T], u3: &[T], v1: &[T], v3: &[T]) -> Outputs {
        let (mut opening, mut ratio) = (0.0, 0.0);
        if let Some(f) = &self.faces {
            if !f.pairs.is_empty() {
                let current = self.scene.solver.geometry == GeometricForm::Current;
                let mut closed = 0usize;
                for p in &f.pairs {
                    let (i, j) = (p.i as usize, p.j as usize);
                    let du = [u1[j].wide() - u1[i].wide(), u3[j].wide() - u3[i].wide()];
                    let delta = if current {
                        pair_stretch(p.n, p.rest, du).0
                    } else {
                        p.n[0] * du[0] + p.n[1] * du[1]
                    };
                    opening += delta;
                    closed +=
                        (delta + p.offset < -CONTACT_REPORT_THRESHOLD * self.lattice.l0) as usize;
                }
                opening /= f.pairs.len() as f64;
                ratio = closed as f64 / f.pairs.len() as f64;
            }
        }
        let drive_u3 = self.driven.first().map_or(0.0, |&d| u3[d as usize].wide());
        let drive_v3 = self.driven.first().map_or(0.0, |&d| v3[d as usize].wide());
        let [a, b] = &self.probes;
        Outputs {
            probe: [a.read(u1), a.read(u3)],
            probe2: [b.read(u1), b.read(u3)],
            opening,
            contact_ratio: ratio,
            drive_u3,
            friction_energy: self.dissipated,
            drive_force: self.cur.drive_force,
            drive_v3,
            probe_v: [a.read(v1), a.read(v3)],
            probe2_v: [b.read(v1), b.read(v3)],
            spectrum: self.cur.spectrum,
        }
    }

    /// The harmonic analysis takes the current step's samples of u3 (in
    /// `cur`, just measured) where they fall in the gates.
    pub(super) fn listen(&mut self) {
        let x = [self.cur.probe[1], self.cur.probe2[1]];
        self.listener
            .take(self.step, x, self.dt, &mut self.cur.spectrum);
    }

    /// The harmonic analysis from the start again (no samples), then the
    /// current step's (the start's, for a simulation at step 0).
    pub(super) fn listen_afresh(&mut self) {
        self.listener = Listener::new(&self.scene, self.dt);
        self.cur.spectrum = Default::default();
        self.listen();
    }

    /// The outputs at the current state t_k.
    pub fn outputs(&self) -> Outputs {
        self.cur
    }

    /// The outputs at time t in [t_{k-1}, t_k], interpolated linearly.
    pub fn outputs_at(&self, t: f64) -> Outputs {
        let tk = self.time();
        if self.step == 0 || t >= tk {
            return self.cur;
        }
        let a = ((t - (tk - self.dt)) / self.dt).clamp(0.0, 1.0);
        Outputs::lerp(&self.prev, &self.cur, a)
    }
}
