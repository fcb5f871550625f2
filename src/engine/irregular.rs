//! The particles off the regular runs (near faces and the crack) in a
//! slot-major layout, so their passes run over many particles at once.
//!
//! Each such particle gets the same number of slots (the most interactions
//! any of them has); slot k of particle p holds its k-th interaction in the
//! order of its interaction list, so the sums are formed in the same order
//! as [`super::operators`]' reference; empty slots point at the particle
//! itself with zero coefficients. Looping over slots outside and particles
//! inside gives independent accumulations the processor can overlap, where
//! one particle's list is a chain of dependent additions.

use super::operators::{Mps, Neighbours, PairCoefficients};
use super::stencil::Moduli;

/// The irregular particles' interactions, slot-major.
#[derive(Debug, Clone)]
pub struct Irregular {
    /// The particles.
    pub particles: Vec<u32>,
    slots: usize,
    /// `nbr[k * P + p]`: the neighbour in slot k of particle p.
    nbr: Vec<u32>,
    /// 1 for a real interaction, 0 for an empty slot.
    mask: Vec<f64>,
    /// Initial offsets (a placeholder of length l0 in empty slots).
    r0: Vec<[f64; 2]>,
    /// Linearised coefficients (zero in empty slots).
    coef: Vec<PairCoefficients>,
    /// Accumulators of the particle count.
    acc: [Vec<f64>; 4],
}

impl Irregular {
    /// The slot layout of `particles` from the interaction lists and their
    /// initial offsets and (linearised) coefficients.
    pub fn new(
        particles: &[u32],
        nb: &Neighbours,
        r0: &[[f64; 2]],
        coef: &[PairCoefficients],
        l0: f64,
    ) -> Self {
        let np = particles.len();
        let slots = particles
            .iter()
            .map(|&i| nb.of(i as usize).len())
            .max()
            .unwrap_or(0);
        let mut ell = Irregular {
            particles: particles.to_vec(),
            slots,
            nbr: vec![0; slots * np],
            mask: vec![0.0; slots * np],
            r0: vec![[l0, 0.0]; slots * np],
            coef: vec![PairCoefficients::default(); slots * np],
            acc: [vec![0.0; np], vec![0.0; np], vec![0.0; np], vec![0.0; np]],
        };
        for (p, &i) in particles.iter().enumerate() {
            let s = nb.start[i as usize] as usize;
            for k in 0..slots {
                let at = k * np + p;
                ell.nbr[at] = i;
                if let Some(&j) = nb.of(i as usize).get(k) {
                    ell.nbr[at] = j;
                    ell.mask[at] = 1.0;
                    ell.r0[at] = r0[s + k];
                    ell.coef[at] = coef[s + k];
                }
            }
        }
        ell
    }

    /// The coefficients of slot `at` for the displacement difference du:
    /// the stored linearised ones, or eq. (1)-(3)'s from r = r0 + du.
    #[inline(always)]
    fn coefficients(&self, at: usize, mps: Option<&Mps>, du: [f64; 2]) -> PairCoefficients {
        match mps {
            None => self.coef[at],
            Some(mps) => {
                let r0 = self.r0[at];
                let c = mps.coefficients(r0, [r0[0] + du[0], r0[1] + du[1]]);
                let w = self.mask[at];
                PairCoefficients {
                    gx: c.gx * w,
                    gz: c.gz * w,
                    lap: c.lap * w,
                }
            }
        }
    }

    /// Pass 1, eq. (1), at the irregular particles: s1, s3 (written at the
    /// particles' indices). `mps` selects the current-configuration form.
    pub fn strain(
        &mut self,
        m: &Moduli,
        mps: Option<&Mps>,
        u1: &[f64],
        u3: &[f64],
        s1: &mut [f64],
        s3: &mut [f64],
    ) {
        let np = self.particles.len();
        let mut acc = std::mem::take(&mut self.acc);
        let [e11, e33, _, _] = &mut acc;
        e11.fill(0.0);
        e33.fill(0.0);
        for k in 0..self.slots {
            for p in 0..np {
                let at = k * np + p;
                let (i, j) = (self.particles[p] as usize, self.nbr[at] as usize);
                let du = [u1[j] - u1[i], u3[j] - u3[i]];
                let c = self.coefficients(at, mps, du);
                e11[p] += du[0] * c.gx;
                e33[p] += du[1] * c.gz;
            }
        }
        for p in 0..np {
            let i = self.particles[p] as usize;
            s1[i] = m.a11 * e11[p] + m.b13 * e33[p];
            s3[i] = m.b13 * e11[p] + m.a33 * e33[p];
        }
        self.acc = acc;
    }

    /// Pass 2, eq. (2)-(3), at the irregular particles: a1, a3 (written at
    /// the particles' indices).
    #[allow(clippy::too_many_arguments)]
    pub fn accel(
        &mut self,
        m: &Moduli,
        mps: Option<&Mps>,
        u1: &[f64],
        u3: &[f64],
        s1: &[f64],
        s3: &[f64],
        a1: &mut [f64],
        a3: &mut [f64],
    ) {
        let np = self.particles.len();
        let mut acc = std::mem::take(&mut self.acc);
        for f in acc.iter_mut() {
            f.fill(0.0);
        }
        let [d1, d3, l1, l3] = &mut acc;
        for k in 0..self.slots {
            for p in 0..np {
                let at = k * np + p;
                let (i, j) = (self.particles[p] as usize, self.nbr[at] as usize);
                let du = [u1[j] - u1[i], u3[j] - u3[i]];
                let c = self.coefficients(at, mps, du);
                d1[p] += (s1[j] + s1[i]) * c.gx;
                d3[p] += (s3[j] + s3[i]) * c.gz;
                l1[p] += du[0] * c.lap;
                l3[p] += du[1] * c.lap;
            }
        }
        for p in 0..np {
            let i = self.particles[p] as usize;
            a1[i] = d1[p] + m.g55 * l1[p];
            a3[i] = d3[p] + m.g55 * l3[p];
        }
        self.acc = acc;
    }
}
