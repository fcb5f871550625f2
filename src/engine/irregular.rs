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
//!
//! The particles are grouped by lattice row, each group slot-major on its
//! own, so the fused sweep handles a row's irregular particles with the
//! row (on the row band's thread).

use super::operators::{Mps, Neighbours, PairCoefficients};
use super::stencil::{Moduli, SRows, RING};

/// The irregular particles' interactions, slot-major within row groups.
#[derive(Debug, Clone)]
pub struct Irregular {
    /// The particles (in index order).
    pub particles: Vec<u32>,
    slots: usize,
    /// Row q's particles are `particles[rows[q]..rows[q + 1]]`.
    rows: Vec<usize>,
    /// Slot k of the group's particle p (group start g, size P) is at
    /// `g * slots + k * P + p`: the neighbour.
    nbr: Vec<u32>,
    /// The neighbour's place in the fused sweep's ring of rows.
    ring_at: Vec<u32>,
    /// Each particle's own place in the ring.
    ring_self: Vec<u32>,
    /// 1 for a real interaction, 0 for an empty slot.
    mask: Vec<f64>,
    /// Initial offsets (a placeholder of length l0 in empty slots).
    r0: Vec<[f64; 2]>,
    /// Linearised coefficients (zero in empty slots).
    coef: Vec<PairCoefficients>,
    /// Accumulators of the largest group.
    acc: [Vec<f64>; 4],
}

/// The ring position of particle j of a lattice with rows of nx.
fn ring_pos(j: usize, nx: usize) -> u32 {
    (((j / nx) % RING) * nx + j % nx) as u32
}

impl Irregular {
    /// The slot layout of `particles` (in index order) from the interaction
    /// lists and their initial offsets and (linearised) coefficients, on a
    /// lattice of `nz` rows of `nx`.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        particles: &[u32],
        nb: &Neighbours,
        r0: &[[f64; 2]],
        coef: &[PairCoefficients],
        l0: f64,
        nx: usize,
        nz: usize,
    ) -> Self {
        let np = particles.len();
        let slots = particles
            .iter()
            .map(|&i| nb.of(i as usize).len())
            .max()
            .unwrap_or(0);
        let rows: Vec<usize> = (0..=nz)
            .map(|q| particles.partition_point(|&i| (i as usize) < q * nx))
            .collect();
        let widest = rows.windows(2).map(|w| w[1] - w[0]).max().unwrap_or(0);
        let mut ell = Irregular {
            particles: particles.to_vec(),
            slots,
            nbr: vec![0; slots * np],
            ring_at: vec![0; slots * np],
            ring_self: particles
                .iter()
                .map(|&i| ring_pos(i as usize, nx))
                .collect(),
            mask: vec![0.0; slots * np],
            r0: vec![[l0, 0.0]; slots * np],
            coef: vec![PairCoefficients::default(); slots * np],
            acc: std::array::from_fn(|_| vec![0.0; widest]),
            rows,
        };
        for q in 0..nz {
            let (g0, g1) = (ell.rows[q], ell.rows[q + 1]);
            let size = g1 - g0;
            for (p, &i) in particles[g0..g1].iter().enumerate() {
                let s = nb.start[i as usize] as usize;
                for k in 0..slots {
                    let at = g0 * slots + k * size + p;
                    ell.nbr[at] = i;
                    ell.ring_at[at] = ring_pos(i as usize, nx);
                    if let Some(&j) = nb.of(i as usize).get(k) {
                        ell.nbr[at] = j;
                        ell.ring_at[at] = ring_pos(j as usize, nx);
                        ell.mask[at] = 1.0;
                        ell.r0[at] = r0[s + k];
                        ell.coef[at] = coef[s + k];
                    }
                }
            }
        }
        ell
    }

    /// The irregular particles of row q.
    pub fn row(&self, q: usize) -> &[u32] {
        &self.particles[self.rows[q]..self.rows[q + 1]]
    }

    /// Fresh accumulators for one thread's groups.
    pub fn accumulators(&self) -> [Vec<f64>; 4] {
        self.acc.clone()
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

    /// Pass 1, eq. (1), at the irregular particles of row q: `put(i, ring
    /// position of i, s1, s3)` for each. `mps` selects the
    /// current-configuration form; `acc` are accumulators of
    /// [`Irregular::accumulators`].
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub fn strain_row(
        &self,
        q: usize,
        m: &Moduli,
        mps: Option<&Mps>,
        u1: &[f64],
        u3: &[f64],
        acc: &mut [Vec<f64>; 4],
        mut put: impl FnMut(usize, usize, f64, f64),
    ) {
        let (g0, g1) = (self.rows[q], self.rows[q + 1]);
        let np = g1 - g0;
        let parts = &self.particles[g0..g1];
        let [e11, e33, _, _] = acc;
        let (e11, e33) = (&mut e11[..np], &mut e33[..np]);
        e11.fill(0.0);
        e33.fill(0.0);
        for k in 0..self.slots {
            let o = g0 * self.slots + k * np;
            for p in 0..np {
                let at = o + p;
                let (i, j) = (parts[p] as usize, self.nbr[at] as usize);
                let du = [u1[j] - u1[i], u3[j] - u3[i]];
                let c = self.coefficients(at, mps, du);
                e11[p] += du[0] * c.gx;
                e33[p] += du[1] * c.gz;
            }
        }
        for p in 0..np {
            let i = parts[p] as usize;
            put(
                i,
                self.ring_self[g0 + p] as usize,
                m.a11 * e11[p] + m.b13 * e33[p],
                m.b13 * e11[p] + m.a33 * e33[p],
            );
        }
    }

    /// Pass 2, eq. (2)-(3), at the irregular particles of row q, with the
    /// pass-1 fields from `s1`, `s3`: `put(i, a1, a3)` for each.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub fn accel_row(
        &self,
        q: usize,
        m: &Moduli,
        mps: Option<&Mps>,
        u1: &[f64],
        u3: &[f64],
        s1: SRows,
        s3: SRows,
        acc: &mut [Vec<f64>; 4],
        mut put: impl FnMut(usize, f64, f64),
    ) {
        let (g0, g1) = (self.rows[q], self.rows[q + 1]);
        let np = g1 - g0;
        let parts = &self.particles[g0..g1];
        let [d1, d3, l1, l3] = acc;
        let (d1, d3, l1, l3) = (&mut d1[..np], &mut d3[..np], &mut l1[..np], &mut l3[..np]);
        for f in [&mut *d1, &mut *d3, &mut *l1, &mut *l3] {
            f.fill(0.0);
        }
        for k in 0..self.slots {
            let o = g0 * self.slots + k * np;
            for p in 0..np {
                let at = o + p;
                let (i, j) = (parts[p] as usize, self.nbr[at] as usize);
                let (ri, rj) = (self.ring_self[g0 + p] as usize, self.ring_at[at] as usize);
                let du = [u1[j] - u1[i], u3[j] - u3[i]];
                let c = self.coefficients(at, mps, du);
                d1[p] += (s1.get(j, rj) + s1.get(i, ri)) * c.gx;
                d3[p] += (s3.get(j, rj) + s3.get(i, ri)) * c.gz;
                l1[p] += du[0] * c.lap;
                l3[p] += du[1] * c.lap;
            }
        }
        for p in 0..np {
            put(
                parts[p] as usize,
                d1[p] + m.g55 * l1[p],
                d3[p] + m.g55 * l3[p],
            );
        }
    }

    /// Pass 1 at every irregular particle: s1, s3 at the particles' indices.
    #[allow(clippy::too_many_arguments)]
    pub fn strain(
        &mut self,
        m: &Moduli,
        mps: Option<&Mps>,
        u1: &[f64],
        u3: &[f64],
        s1: &mut [f64],
        s3: &mut [f64],
    ) {
        let mut acc = std::mem::take(&mut self.acc);
        for q in 0..self.rows.len() - 1 {
            self.strain_row(q, m, mps, u1, u3, &mut acc, |i, _, a, b| {
                s1[i] = a;
                s3[i] = b;
            });
        }
        self.acc = acc;
    }

    /// Pass 2 at every irregular particle: a1, a3 at the particles' indices
    /// (`nx` the row length).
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
        nx: usize,
    ) {
        let mut acc = std::mem::take(&mut self.acc);
        let (s1, s3) = (SRows::full(s1, nx), SRows::full(s3, nx));
        for q in 0..self.rows.len() - 1 {
            self.accel_row(q, m, mps, u1, u3, s1, s3, &mut acc, |i, a, b| {
                a1[i] = a;
                a3[i] = b;
            });
        }
        self.acc = acc;
    }
}
