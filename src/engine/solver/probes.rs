//! The outputs: the two probes' bilinear reads of the displacement field,
//! the crack's mean opening and contact ratio, the driven face's u3 and the
//! friction energy, at each step and interpolated to a communication time.

use super::*;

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
}

impl Outputs {
    pub(super) fn lerp(a: &Outputs, b: &Outputs, t: f64) -> Outputs {
        let l = |x: f64, y: f64| x + (y - x) * t;
        Outputs {
            probe: [l(a.probe[0], b.probe[0]), l(a.probe[1], b.probe[1])],
            probe2: [l(a.probe2[0], b.probe2[0]), l(a.probe2[1], b.probe2[1])],
            opening: l(a.opening, b.opening),
            contact_ratio: l(a.contact_ratio, b.contact_ratio),
            drive_u3: l(a.drive_u3, b.drive_u3),
            friction_energy: l(a.friction_energy, b.friction_energy),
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
            Some(f) => self.measure_in(&f.u1, &f.u3),
            None => self.measure_in(&self.u1, &self.u3),
        }
    }

    /// The outputs of the displacements u1, u3 (either precision).
    pub(super) fn measure_in<T: Real>(&self, u1: &[T], u3: &[T]) -> Outputs {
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
        Outputs {
            probe: [self.probes[0].read(u1), self.probes[0].read(u3)],
            probe2: [self.probes[1].read(u1), self.probes[1].read(u3)],
            opening,
            contact_ratio: ratio,
            drive_u3,
            friction_energy: self.dissipated,
        }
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
